// The 50 Hz task's law for a joint's command (docs/running.md):
//   q_cmd = clamp(q_des + c, joint range)        c = sum of the trajectory-rate corrections
//   v_sp  = v_des + k_pos * (q_cmd - q_meas)     held for the joint-loop ticks that follow
#pragma once

#include <jointd/hal/backend.hpp>

#include <algorithm>

namespace jointd::core {

inline double commanded_position(double desired, double correction,
                                 const hal::JointInfo& joint) noexcept {
  return std::clamp(desired + correction, joint.position_min, joint.position_max);
}

inline double velocity_setpoint(double feedforward, double position_gain, double commanded,
                                double measured) noexcept {
  return feedforward + position_gain * (commanded - measured);
}

}  // namespace jointd::core
