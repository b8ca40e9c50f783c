// Turns a counter the RT thread only increments (overruns, telemetry drops) into warnings a
// non-RT thread logs at most once per interval: "12 overruns in the last 5.0 s (340 in total)".
// The RT thread never logs; whoever polls the counter decides when a report is due.
#pragma once

#include <chrono>
#include <cstdint>
#include <optional>

namespace jointd::rt {

class RateLimitedCounter {
 public:
  using Clock = std::chrono::steady_clock;

  struct Report {
    std::uint64_t increase = 0;  // since the previous report (or since the start)
    std::uint64_t total = 0;
    Clock::duration window{};  // time since the previous report (or since the start)
  };

  RateLimitedCounter(Clock::duration min_interval, Clock::time_point start) noexcept
      : min_interval_(min_interval), last_report_(start) {}

  // A report when the counter grew and the last report is at least min_interval old. Increases
  // seen in between are not lost: they add up into the next report.
  std::optional<Report> poll(std::uint64_t total, Clock::time_point now) noexcept {
    if (total <= reported_total_ || now - last_report_ < min_interval_) return std::nullopt;
    const Report report{total - reported_total_, total, now - last_report_};
    reported_total_ = total;
    last_report_ = now;
    return report;
  }

 private:
  Clock::duration min_interval_;
  Clock::time_point last_report_;
  std::uint64_t reported_total_ = 0;
};

}  // namespace jointd::rt
