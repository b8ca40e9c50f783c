#include "core/stop_ramp.hpp"

#include <algorithm>
#include <cmath>

namespace jointd::core {

StopRamp::StopRamp(double ramp_s, double duration_s, double period)
    : ticks_(std::max<std::uint64_t>(1, std::llround(ramp_s / period))),
      duration_s_(duration_s),
      period_(period) {}

}  // namespace jointd::core
