// Test fixture: a joint's velocity as a first-order lag behind the motor voltage, the way a DC
// motor behind a 156:1 gearbox responds once the current loop is fast: dω/dt = (g·u − load − ω)/τ,
// with `load` the disturbance expressed as the speed it costs. Discretised exactly per tick.
#pragma once

#include <cmath>

namespace jointd::test {

class VelocityPlant {
 public:
  static constexpr double kGain = 0.22;          // (rad/s)/V: 24 V gives about 5.3 rad/s unloaded
  static constexpr double kTimeConstant = 0.05;  // s

  explicit VelocityPlant(double period_s) : decay_(std::exp(-period_s / kTimeConstant)) {}

  double step(double voltage) {
    velocity_ = decay_ * velocity_ + (1.0 - decay_) * (kGain * voltage - load_);
    return velocity_;
  }
  double velocity() const { return velocity_; }
  void set_load(double speed_lost) { load_ = speed_lost; }

 private:
  double decay_;
  double velocity_ = 0.0;
  double load_ = 0.0;
};

}  // namespace jointd::test
