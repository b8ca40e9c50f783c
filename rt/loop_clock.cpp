#include <jointd/rt/loop_clock.hpp>

#include <cerrno>
#include <ctime>

namespace jointd::rt {

namespace {

constexpr std::int64_t kNanosPerSecond = 1'000'000'000;

timespec to_timespec(std::chrono::nanoseconds t) noexcept {
  return timespec{static_cast<time_t>(t.count() / kNanosPerSecond),
                  static_cast<long>(t.count() % kNanosPerSecond)};
}

}  // namespace

ClockCounters LoopClock::counters() const noexcept {
  return ClockCounters{ticks_.load(std::memory_order_relaxed),
                       overruns_.load(std::memory_order_relaxed),
                       missed_periods_.load(std::memory_order_relaxed)};
}

std::uint64_t LoopClock::count_tick(std::uint64_t missed,
                                    std::chrono::nanoseconds latency) noexcept {
  // Single writer (the RT thread): load + store instead of a locked read-modify-write.
  ticks_.store(ticks_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  if (missed > 0) {
    overruns_.store(overruns_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    missed_periods_.store(missed_periods_.load(std::memory_order_relaxed) + missed,
                          std::memory_order_relaxed);
  }
  latency_.record(latency);
  return missed + 1;
}

std::chrono::nanoseconds MonotonicTimeSource::now() noexcept {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::chrono::nanoseconds(static_cast<std::int64_t>(ts.tv_sec) * kNanosPerSecond +
                                  ts.tv_nsec);
}

void MonotonicTimeSource::sleep_until(std::chrono::nanoseconds deadline) noexcept {
  const timespec target = to_timespec(deadline);
  // An absolute deadline makes resuming after a signal exact: just sleep again.
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &target, nullptr) == EINTR) {
  }
}

MonotonicTimeSource& monotonic_time() noexcept {
  static MonotonicTimeSource source;
  return source;
}

void PeriodicClock::start() noexcept {
  deadline_ = time_.now();
}

std::uint64_t PeriodicClock::wait_next_tick() noexcept {
  deadline_ += period();
  std::uint64_t missed = 0;
  const std::chrono::nanoseconds now = time_.now();
  if (now > deadline_) {
    // Every deadline up to now is lost; the next one strictly in the future keeps the phase.
    missed = static_cast<std::uint64_t>((now - deadline_) / period()) + 1;
    deadline_ += period() * static_cast<std::int64_t>(missed);
  }
  time_.sleep_until(deadline_);
  return count_tick(missed, time_.now() - deadline_);
}

std::uint64_t LockstepClock::wait_next_tick() noexcept {
  advance_();
  return count_tick(0, std::chrono::nanoseconds(0));
}

}  // namespace jointd::rt
