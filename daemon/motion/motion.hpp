// Trajectories of the 50 Hz task: per-joint desired position and velocity, and the phase of the
// cyclic motion that learning controllers index by. Built off the RT path from the config;
// sample() is [RT]: no allocation, no exception.
//
// Timeline of a run: `settle_s` of a smooth blend from the posture measured at start to the
// motion's rest posture (no phase, nothing learns), then the cyclic motion, cycle after cycle.
#pragma once

#include <algorithm>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace jointd::motion {

// A cyclic motion about a rest posture; positions in rad, time in s from the motion's start.
class CyclicMotion {
 public:
  virtual ~CyclicMotion() = default;
  virtual double period() const noexcept = 0;
  // Desired positions and velocities of every joint at phase in [0, 1).
  virtual void sample(double phase, std::span<double> position,
                      std::span<double> velocity) const noexcept = 0;
  // The posture at phase 0, where the motion starts and each cycle ends.
  std::vector<double> rest_posture() const;

 protected:
  explicit CyclicMotion(std::size_t joints) : joints_(joints) {}
  std::size_t joints_;
};

// The paper's crouch: every joint moves from `rest` by `amplitude` and back once per period along
// s(phase) = (1 - cos 2 pi phase) / 2, smooth in position and velocity (zero velocity at both
// ends). The paper's crouch is hip 22, knee 35, ankle 16 degrees of pitch.
class Crouch final : public CyclicMotion {
 public:
  Crouch(std::vector<double> rest, std::vector<double> amplitude, double period_s);
  double period() const noexcept override { return period_; }
  void sample(double phase, std::span<double> position,
              std::span<double> velocity) const noexcept override;

 private:
  std::vector<double> rest_;
  std::vector<double> amplitude_;
  double period_;
};

// A stepping gait: each joint follows rest + a1 sin(2 pi (phase + shift)) + a2 sin(4 pi (...)),
// with per-joint first and second harmonic amplitudes and a phase shift (0.5 for the other leg),
// smooth everywhere. The config gives the harmonics; docs/running.md shows the default gait.
class Gait final : public CyclicMotion {
 public:
  struct JointWave {
    double first = 0;   // rad
    double second = 0;  // rad
    double shift = 0;   // fraction of a cycle
  };
  Gait(std::vector<double> rest, std::vector<JointWave> waves, double period_s);
  double period() const noexcept override { return period_; }
  void sample(double phase, std::span<double> position,
              std::span<double> velocity) const noexcept override;

 private:
  std::vector<double> rest_;
  std::vector<JointWave> waves_;
  double period_;
};

// What the 50 Hz task needs each tick.
struct Setpoints {
  std::span<double> position;
  std::span<double> velocity;
  double phase = 0;
  std::uint64_t cycle = 0;
  bool cyclic = false;  // false while settling or stopped: no phase, nothing learns
};

// The run's timeline: settle from the start posture to the motion's rest posture along a quintic
// blend (zero velocity and acceleration at both ends), then cycle.
class Trajectory {
 public:
  Trajectory(std::unique_ptr<CyclicMotion> motion, double settle_s);

  // Off-RT, before the loop: where the robot is when the daemon takes over.
  void set_start_posture(std::span<const double> measured);
  // [RT] The same while the loop runs, for a motion started later (`posture` has a value per
  // joint, as set_start_posture checked).
  void restart_from(std::span<const double> posture) noexcept {
    std::copy(posture.begin(), posture.end(), start_.begin());
  }
  // [RT] Desired state at `time` s since the loop started.
  void sample(double time, Setpoints& out) const noexcept;

  const CyclicMotion& motion() const noexcept { return *motion_; }
  double settle_time() const noexcept { return settle_s_; }

 private:
  std::unique_ptr<CyclicMotion> motion_;
  double settle_s_;
  std::vector<double> start_;
  std::vector<double> rest_;
};

}  // namespace jointd::motion
