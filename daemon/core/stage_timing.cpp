#include "core/stage_timing.hpp"

#include <cstdio>

namespace jointd::core {

namespace {

std::chrono::nanoseconds nanoseconds_of(double seconds) {
  return std::chrono::nanoseconds(static_cast<std::int64_t>(seconds * 1e9 + 0.5));
}

double microseconds_of(std::chrono::nanoseconds duration) {
  return static_cast<double>(duration.count()) / 1e3;
}

}  // namespace

StageTiming::StageTiming(const StageTimingSettings& settings,
                         std::vector<TimedController> controllers,
                         std::vector<TimedInstance> instances)
    : enabled_(settings.enabled),
      controllers_(std::move(controllers)),
      instances_(std::move(instances)),
      entries_(std::make_unique<Entry[]>(kStageCount + controllers_.size() + instances_.size())),
      pending_(controllers_.size(), Time{-1}) {
  for (std::size_t s = 0; s < kStageCount; ++s) {
    entries_[s].budget = nanoseconds_of(settings.budget(static_cast<Stage>(s)));
  }
  for (std::size_t c = 0; c < controllers_.size(); ++c) {
    entries_[kStageCount + c].budget = nanoseconds_of(settings.controller);
  }
}

void StageTiming::close_tick() noexcept {
  for (std::size_t c = 0; c < pending_.size(); ++c) {
    if (pending_[c] < Time{0}) continue;
    entries_[kStageCount + c].add(pending_[c]);
    pending_[c] = Time{-1};
  }
}

StageSummary StageTiming::Entry::summary() const noexcept {
  const DurationHistogram::Snapshot snapshot = histogram.snapshot();
  return StageSummary{snapshot.count(),
                      microseconds_of(snapshot.percentile(0.50)),
                      microseconds_of(snapshot.percentile(0.99)),
                      microseconds_of(snapshot.max()),
                      microseconds_of(budget),
                      over_budget.load(std::memory_order_relaxed)};
}

StageBudgetWarnings::StageBudgetWarnings(const StageTiming& timing, Clock::duration interval,
                                         Clock::time_point start)
    : timing_(timing),
      counter_(interval, start),
      counts_(timing.entry_count(), 0),
      reported_(timing.entry_count(), 0) {}

std::optional<std::string> StageBudgetWarnings::poll(Clock::time_point now) {
  // Each entry's count read once, so the line's parts add up to its total.
  std::uint64_t total = 0;
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    counts_[i] = timing_.over_budget(i);
    total += counts_[i];
  }
  const std::optional<rt::RateLimitedCounter::Report> report = counter_.poll(total, now);
  if (!report) return std::nullopt;
  char text[160];
  std::snprintf(text, sizeof text, "over budget in the last %.1f s:",
                std::chrono::duration<double>(report->window).count());
  std::string line = text;
  const char* separator = " ";
  for (std::size_t i = 0; i < counts_.size(); ++i) {
    if (counts_[i] <= reported_[i]) continue;
    const std::uint64_t times = counts_[i] - reported_[i];
    reported_[i] = counts_[i];
    const StageSummary summary = timing_.entry_summary(i);
    const std::string_view name = timing_.entry_name(i);
    std::snprintf(text, sizeof text, "%s%.*s %llu time%s (budget %.0f us, longest %.1f us)",
                  separator, static_cast<int>(name.size()), name.data(),
                  static_cast<unsigned long long>(times), times == 1 ? "" : "s", summary.budget_us,
                  summary.max_us);
    line += text;
    separator = ", ";
  }
  std::snprintf(text, sizeof text, "; %llu in all", static_cast<unsigned long long>(report->total));
  return line + text;
}

}  // namespace jointd::core
