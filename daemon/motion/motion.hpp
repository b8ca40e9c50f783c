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

// A cyclic motion: every joint's position against the phase, and a period; positions in rad,
// time in s. Motion files (docs/motions.md) give it as keyframes or as one of the two shapes the
// paper's experiments were written in.
class CyclicMotion {
 public:
  virtual ~CyclicMotion() = default;
  double period() const noexcept { return period_; }
  std::size_t joints() const noexcept { return joints_; }
  // [RT] Desired positions and velocities of every joint at phase in [0, 1).
  virtual void sample(double phase, std::span<double> position,
                      std::span<double> velocity) const noexcept = 0;
  // [RT] Their accelerations (rad/s²).
  virtual void sample_acceleration(double phase, std::span<double> acceleration) const noexcept = 0;
  // The posture a run settles into before the motion: its lead-in's first (below), else phase 0,
  // where each cycle ends.
  std::vector<double> rest_posture() const;
  // A motion that cannot start standing still at its phase 0 — a walk, whose body moves there —
  // plays a lead-in first: from a posture it stands in, still, into phase 0 of its first cycle,
  // once after the settle (nothing learns in it). 0: none.
  virtual double lead_in_s() const noexcept { return 0; }
  // [RT] Its positions and velocities `time` s into the lead-in.
  virtual void sample_lead_in(double /*time*/, std::span<double> /*position*/,
                              std::span<double> /*velocity*/) const noexcept {}
  // A motion that cannot stop standing still at its phase 0 — a walk — plays a lead-out at a
  // stop (or before a switch to another motion): from phase 0, where the cycle ended, into its
  // rest posture (the lead-in's first), still, which the stop then holds (nothing learns in it).
  // 0: none, the stop holds phase 0.
  virtual double lead_out_s() const noexcept { return 0; }
  // [RT] Its positions and velocities `time` s into the lead-out.
  virtual void sample_lead_out(double /*time*/, std::span<double> /*position*/,
                               std::span<double> /*velocity*/) const noexcept {}
  // How long the hold lasts before a start plays the lead-in again (a start earlier waits for
  // it); 0: at once.
  virtual double restart_standing_s() const noexcept { return 0; }

 protected:
  CyclicMotion(std::size_t joints, double period_s);
  std::size_t joints_;
  double period_;
};

// One joint's path over a cycle, in rad against the phase: held at one position, or the periodic
// trigonometric interpolant of keyframes at the equispaced phases k / N (Boost.Math's
// cardinal_trigonometric): infinitely smooth, across the wrap too, and exact for any motion of
// fewer than N / 2 harmonics — the crouch's one, the gait's two — up to rounding; or, for
// keyframes at free phases (a capture's, an animation tool's time stamps), GSL's periodic cubic
// spline through them: continuous in position, velocity and acceleration, across the wrap too.
class JointPath {
 public:
  explicit JointPath(double held);
  explicit JointPath(const std::vector<double>& keyframes);  // at least one
  // Keyframes at `phases`, increasing in [0, 1), one value each; at least two.
  JointPath(const std::vector<double>& phases, const std::vector<double>& keyframes);
  ~JointPath();
  JointPath(JointPath&&) noexcept;
  JointPath& operator=(JointPath&&) noexcept;

  // [RT] Position and its first and second derivatives against the phase (rad per cycle, per
  // cycle squared).
  double position(double phase) const noexcept;
  double rate(double phase) const noexcept;
  double curvature(double phase) const noexcept;

 private:
  struct Interpolant;
  double held_ = 0;
  std::unique_ptr<const Interpolant> interpolant_;  // none: held
};

// A motion of keyframes: one path per joint.
class KeyframedMotion final : public CyclicMotion {
 public:
  KeyframedMotion(std::vector<JointPath> paths, double period_s);
  void sample(double phase, std::span<double> position,
              std::span<double> velocity) const noexcept override;
  void sample_acceleration(double phase, std::span<double> acceleration) const noexcept override;

 private:
  std::vector<JointPath> paths_;
};

// The paper's crouch: every joint moves from `rest` by `amplitude` and back once per period along
// s(phase) = (1 - cos 2 pi phase) / 2, still at both ends. Evaluated by the very expressions the
// crouch had before motion files, so its experiments reproduce to the last digit.
class RaisedCosineMotion final : public CyclicMotion {
 public:
  RaisedCosineMotion(std::vector<double> rest, std::vector<double> amplitude, double period_s);
  void sample(double phase, std::span<double> position,
              std::span<double> velocity) const noexcept override;
  void sample_acceleration(double phase, std::span<double> acceleration) const noexcept override;

 private:
  std::vector<double> rest_;
  std::vector<double> amplitude_;
};

// The stepping gait: each joint follows rest + first (sin 2 pi (phase + shift) - sin 2 pi shift)
// + second (sin 4 pi (phase + shift) - sin 4 pi shift), at rest at phase 0. Evaluated by the very
// expressions the gait had before motion files, so its experiments reproduce to the last digit.
class TwoHarmonicsMotion final : public CyclicMotion {
 public:
  struct JointWave {
    double first = 0;   // rad
    double second = 0;  // rad
    double shift = 0;   // fraction of a cycle
  };
  TwoHarmonicsMotion(std::vector<double> rest, std::vector<JointWave> waves, double period_s);
  void sample(double phase, std::span<double> position,
              std::span<double> velocity) const noexcept override;
  void sample_acceleration(double phase, std::span<double> acceleration) const noexcept override;

 private:
  std::vector<double> rest_;
  std::vector<JointWave> waves_;
};

// What the 50 Hz task needs each tick.
struct Setpoints {
  std::span<double> position;
  std::span<double> velocity;
  double phase = 0;
  std::uint64_t cycle = 0;
  bool cyclic = false;   // false while settling or stopped: no phase, nothing learns
  double lead_in = -1;   // s into the motion's lead-in (CyclicMotion::lead_in_s), -1 outside it
  double lead_out = -1;  // s into its lead-out, the stop steps (CyclicMotion::lead_out_s), or -1
};

// The run's timeline over a library of motions, one of them current: settle from the start
// posture to the current motion's rest posture along a quintic blend (zero velocity and
// acceleration at both ends), then cycle. A switch to another motion (blend_into) replaces the
// settle by a quintic Hermite blend from the current motion's state at the end of a cycle
// (position, velocity, acceleration at phase 0) to the next motion's at its start, so neither
// the position nor the velocity steps, then cycles the next motion.
class Trajectory {
 public:
  // `names` one per motion; `current` the run's first, also the one a start without a name asks
  // for.
  Trajectory(std::vector<std::unique_ptr<CyclicMotion>> motions, std::vector<std::string> names,
             std::size_t current, double settle_s);
  Trajectory(std::unique_ptr<CyclicMotion> motion, double settle_s);

  // Off-RT, before the loop: where the robot is when the daemon takes over.
  void set_start_posture(std::span<const double> measured);
  // [RT] The same while the loop runs, for a motion started later (`posture` has a value per
  // joint, as set_start_posture checked): the settle from there.
  void restart_from(std::span<const double> posture) noexcept {
    std::copy(posture.begin(), posture.end(), start_.begin());
    switching_ = false;
  }
  // [RT] Makes `motion` current (an index of the library), the settle or blend into it next.
  void select(std::size_t motion) noexcept { current_ = motion; }
  // [RT] Makes `motion` current, reached from the current motion's phase 0 by the switch blend.
  void blend_into(std::size_t motion) noexcept;
  // [RT] Makes `motion` current, reached by the switch blend from `posture`, standing still.
  void blend_from(std::span<const double> posture, std::size_t motion) noexcept;
  // [RT] Desired state at `time` s since the settle or blend began.
  void sample(double time, Setpoints& out) const noexcept;

  const CyclicMotion& motion() const noexcept { return *motions_[current_]; }
  const CyclicMotion& motion_at(std::size_t index) const noexcept { return *motions_[index]; }
  std::size_t current() const noexcept { return current_; }
  std::size_t motion_count() const noexcept { return motions_.size(); }
  const std::vector<std::string>& names() const noexcept { return names_; }
  std::size_t default_motion() const noexcept { return default_; }
  double settle_time() const noexcept { return settle_s_; }

 private:
  void aim_at(std::size_t motion) noexcept;  // the blend's end: `motion` at phase 0
  void sample_blend(double time, Setpoints& out) const noexcept;

  std::vector<std::unique_ptr<CyclicMotion>> motions_;
  std::vector<std::string> names_;
  std::vector<std::vector<double>> rest_;  // each motion's
  std::size_t default_;
  std::size_t current_;
  double settle_s_;
  std::vector<double> start_;
  // The switch blend's ends: the previous motion's state at phase 0, the next one's.
  bool switching_ = false;
  std::vector<double> from_position_, from_velocity_, from_acceleration_;
  std::vector<double> to_velocity_, to_acceleration_, scratch_;
};

}  // namespace jointd::motion
