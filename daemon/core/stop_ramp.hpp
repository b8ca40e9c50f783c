// How a run ends: on a stop request, or once its duration is reached, the motor commands fall
// linearly to zero over the ramp, tick by tick, and the run is finished on the tick whose command
// is zero. [RT] after construction.
#pragma once

#include <cstdint>

namespace jointd::core {

class StopRamp {
 public:
  // `ramp_s` long (at least one tick), at a loop of `period` s; `duration_s` 0 = no time limit.
  StopRamp(double ramp_s, double duration_s, double period);

  // [RT] Before the tick's commands go out: starts the ramp when a stop is requested or the
  // tick at `time` s reaches the duration. Once started, it runs to its end.
  // Inline, like advance(): every tick calls both.
  void check(bool stop_requested, double time) noexcept {
    if (ramping_) return;
    if (stop_requested || (duration_s_ > 0 && time + 0.5 * period_ >= duration_s_)) {
      ramping_ = true;
      ticks_left_ = ticks_;
    }
  }
  bool ramping() const noexcept { return ramping_; }
  // The factor of this tick's motor commands: 1 at the start, 0 at the end.
  double scale() const noexcept {
    return static_cast<double>(ticks_left_) / static_cast<double>(ticks_);
  }
  // [RT] After the tick's commands went out: true once the zero command has.
  bool advance() noexcept {
    if (!ramping_) return false;
    if (ticks_left_ == 0) return true;
    --ticks_left_;
    return false;
  }

  std::uint64_t ticks() const noexcept { return ticks_; }

 private:
  std::uint64_t ticks_;
  std::uint64_t ticks_left_ = 0;
  double duration_s_;
  double period_;
  bool ramping_ = false;
};

}  // namespace jointd::core
