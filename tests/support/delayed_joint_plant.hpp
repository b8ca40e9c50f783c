// A small test plant for learning feed-forward: one joint (inertia, viscous friction, a cyclic load
// torque) under a 250 Hz PI velocity loop, commanded at 50 Hz with a velocity setpoint
// v_sp = v_des + k_pos * (q_des + correction - q) that reaches the loop `delay_ticks` 50 Hz ticks
// late — the actuator delay of the paper's temporal-credit problem, in miniature.
#pragma once

#include <cmath>
#include <cstddef>
#include <numbers>
#include <vector>

namespace jointd::test {

struct DelayedJointPlant {
  struct Config {
    std::size_t delay_ticks = 6;  // of the 50 Hz task
    double period_s = 4.0;        // of the cyclic motion
    double amplitude = 0.3;       // rad
    double load_amplitude = 2.0;  // N m
    double load_offset = 1.0;     // N m, gravity-like
    double inertia = 0.2;         // kg m^2
    double friction = 0.5;        // N m s/rad
    double kv = 8.0;              // velocity loop P (N m per rad/s)
    double ki = 10.0;             // velocity loop I
    double k_pos = 2.0;           // 1/s, position-to-velocity gain at 50 Hz: loose
  };

  static constexpr double kTrajectoryDt = 0.02;
  static constexpr int kJointTicksPerTrajectoryTick = 5;

  explicit DelayedJointPlant(const Config& config)
      : cfg(config), pending(config.delay_ticks + 1, 0.0) {
    position = desired(0);
  }

  double desired(double t) const {
    return cfg.amplitude * std::sin(2 * std::numbers::pi * t / cfg.period_s);
  }
  double desired_velocity(double t) const {
    const double w = 2 * std::numbers::pi / cfg.period_s;
    return cfg.amplitude * w * std::cos(w * t);
  }
  double phase() const { return std::fmod(time, cfg.period_s) / cfg.period_s; }
  std::size_t ticks_per_cycle() const {
    return static_cast<std::size_t>(std::lround(cfg.period_s / kTrajectoryDt));
  }

  // One 50 Hz tick: send the setpoint formed from `correction`, then run five 250 Hz PI ticks.
  void step(double correction) {
    const double setpoint =
        desired_velocity(time) + cfg.k_pos * (desired(time) + correction - position);
    pending[head] = setpoint;
    head = (head + 1) % pending.size();
    const double applied = pending[head];  // the setpoint of delay_ticks ago
    const double dt = kTrajectoryDt / kJointTicksPerTrajectoryTick;
    for (int i = 0; i < kJointTicksPerTrajectoryTick; ++i) {
      const double error = applied - velocity;
      integral += cfg.ki * error * dt;
      const double torque = cfg.kv * error + integral;
      const double load =
          cfg.load_offset +
          cfg.load_amplitude * std::sin(2 * std::numbers::pi * (time / cfg.period_s) + 1.0);
      velocity += dt * (torque - cfg.friction * velocity - load) / cfg.inertia;
      position += dt * velocity;
      time += dt;
    }
  }

  Config cfg;
  std::vector<double> pending;
  std::size_t head = 0;
  double time = 0;
  double position = 0;
  double velocity = 0;
  double integral = 0;
};

}  // namespace jointd::test
