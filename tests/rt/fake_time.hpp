// A simulated TimeSource for clock tests: time moves only when the test does work or the clock
// sleeps, so overrun and phase logic are tested without depending on the machine's timing.
#pragma once

#include <jointd/rt/loop_clock.hpp>

#include <chrono>

namespace jointd::test {

class FakeTime final : public rt::TimeSource {
 public:
  explicit FakeTime(std::chrono::nanoseconds start) : now_(start) {}

  std::chrono::nanoseconds now() noexcept override { return now_; }
  void sleep_until(std::chrono::nanoseconds deadline) noexcept override {
    if (deadline > now_) now_ = deadline;
    now_ += wake_latency;
    ++sleeps;
  }

  // The loop body taking `duration`.
  void work(std::chrono::nanoseconds duration) { now_ += duration; }

  std::chrono::nanoseconds wake_latency{0};  // added to every sleep, like a scheduler's delay
  int sleeps = 0;

 private:
  std::chrono::nanoseconds now_;
};

}  // namespace jointd::test
