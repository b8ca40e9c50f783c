#include "core/stop_ramp.hpp"

#include <algorithm>
#include <cmath>

namespace jointd::core {

StopRamp::StopRamp(double ramp_s, double duration_s, double period)
    : ticks_(std::max<std::uint64_t>(1, std::llround(ramp_s / period))),
      duration_s_(duration_s),
      period_(period) {}

void StopRamp::check(bool stop_requested, double time) noexcept {
  if (ramping_) return;
  if (stop_requested || (duration_s_ > 0 && time + 0.5 * period_ >= duration_s_)) {
    ramping_ = true;
    ticks_left_ = ticks_;
  }
}

bool StopRamp::advance() noexcept {
  if (!ramping_) return false;
  if (ticks_left_ == 0) return true;
  --ticks_left_;
  return false;
}

}  // namespace jointd::core
