// The clock seam of the control loops. The loop body is the same for both clocks:
//
//   clock.start();
//   while (running) {
//     tick += clock.wait_next_tick();  // periods elapsed, > 1 after an overrun
//     read HAL, run the stacks, write HAL
//   }
//
// PeriodicClock sleeps to absolute deadlines on CLOCK_MONOTONIC (next += period). When an
// iteration overran one or more deadlines it does not run the missed ticks back to back: it counts
// them, skips ahead to the next deadline still in the future and so keeps the loop's phase (as
// ros2_control's loop does); the caller learns how many periods elapsed. The wake-up latency of
// each tick goes into a histogram.
//
// LockstepClock does not sleep: it calls `advance` (the HAL backend's advance(), which steps the
// simulation by one period) and returns one period, so the loop runs as fast as the simulation
// allows and deterministically. It records zero latency.
//
// The RT thread calls start() and wait_next_tick(); counters() and latency() are for any thread.
#pragma once

#include <jointd/rt/latency_histogram.hpp>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <functional>
#include <tuple>
#include <utility>

#include <jointd/settings/fields.hpp>

namespace jointd::rt {

struct ClockCounters {
  std::uint64_t ticks = 0;  // returns of wait_next_tick(); published as the loop's ticks
  std::uint64_t overruns = 0;
  std::uint64_t missed_periods = 0;

  // What stats and the run report publish (the clock's ticks equal the loop's).
  static constexpr auto fields() {
    using C = ClockCounters;
    return std::tuple{
        settings::counter("overruns", &C::overruns,
                          "ticks whose previous iteration missed its deadline"),
        settings::counter("missed_periods", &C::missed_periods,
                          "deadlines skipped in all; ticks + missed_periods = periods elapsed"),
    };
  }
};

class LoopClock {
 public:
  explicit LoopClock(std::chrono::nanoseconds period) noexcept : period_(period) {}
  virtual ~LoopClock() = default;
  LoopClock(const LoopClock&) = delete;
  LoopClock& operator=(const LoopClock&) = delete;

  // [RT] Sets the phase origin: the first deadline is one period from now.
  virtual void start() noexcept = 0;
  // [RT] Returns at the next tick; the number of periods since the previous tick (>= 1).
  virtual std::uint64_t wait_next_tick() noexcept = 0;

  std::chrono::nanoseconds period() const noexcept { return period_; }
  ClockCounters counters() const noexcept;
  const LatencyHistogram& latency() const noexcept { return latency_; }

 protected:
  // [RT] Book-keeping shared by the clocks; returns the periods elapsed (missed + 1).
  std::uint64_t count_tick(std::uint64_t missed, std::chrono::nanoseconds latency) noexcept;

 private:
  std::chrono::nanoseconds period_;
  LatencyHistogram latency_;
  std::atomic<std::uint64_t> ticks_{0};
  std::atomic<std::uint64_t> overruns_{0};
  std::atomic<std::uint64_t> missed_periods_{0};
};

// Where PeriodicClock gets the time and sleeps; tests substitute a simulated one.
class TimeSource {
 public:
  virtual ~TimeSource() = default;
  virtual std::chrono::nanoseconds now() noexcept = 0;
  // Returns at or after the absolute time `deadline` (of now()'s clock).
  virtual void sleep_until(std::chrono::nanoseconds deadline) noexcept = 0;
};

// CLOCK_MONOTONIC with clock_nanosleep(TIMER_ABSTIME), resumed after signals.
class MonotonicTimeSource final : public TimeSource {
 public:
  std::chrono::nanoseconds now() noexcept override;
  void sleep_until(std::chrono::nanoseconds deadline) noexcept override;
};

MonotonicTimeSource& monotonic_time() noexcept;

class PeriodicClock final : public LoopClock {
 public:
  explicit PeriodicClock(std::chrono::nanoseconds period,
                         TimeSource& time = monotonic_time()) noexcept
      : LoopClock(period), time_(time) {}

  void start() noexcept override;
  std::uint64_t wait_next_tick() noexcept override;

 private:
  TimeSource& time_;
  std::chrono::nanoseconds deadline_{0};  // of the tick that last returned
};

class LockstepClock final : public LoopClock {
 public:
  // `advance` must not throw; it runs on the RT thread once per tick.
  LockstepClock(std::chrono::nanoseconds period, std::function<void()> advance)
      : LoopClock(period), advance_(std::move(advance)) {}

  void start() noexcept override {}
  std::uint64_t wait_next_tick() noexcept override;

 private:
  std::function<void()> advance_;
};

}  // namespace jointd::rt
