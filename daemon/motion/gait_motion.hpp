// A walk as a cyclic motion (docs/motions.md, "Gait"): the joints' paths of the steady stride,
// one cycle, as the periodic interpolant of the plan's samples, the lead-in from standing into it
// and the stop steps (lead-out) from it back to standing, both as sampled tables, all solved when
// the motion is loaded (motion/gait_plan.hpp and the legs' inverse kinematics); the RT path only
// interpolates them. It carries the plan's ZMP and support alongside, for the balance statistics
// and the stabiliser.
#pragma once

#include <cstddef>
#include <span>
#include <vector>

#include "motion/motion.hpp"

namespace jointd::motion {

// The planned balance at one instant, on the ground relative to the pelvis (x its heading): the
// frame of the balance estimate (daemon/balance).
struct GaitPoint {
  double zmp_x = 0, zmp_y = 0;  // m
  int support = 0;              // 0 both feet, 1 the left, 2 the right
  double step = 0;              // the plan's step, 0 the first (the stand before it too)
  double stabilised = 1;  // the share of the stabiliser's shift taken (the stop's stand: to 0)
  // m, the centre of mass relative to each ankle (the foot link's origin), as the measurement
  // gives it from the joints' angles (daemon/balance): the stabiliser's reference for its CoM.
  double com_from_left_x = 0, com_from_left_y = 0;
  double com_from_right_x = 0, com_from_right_y = 0;
};

// Per joint, per sample of a plan: the angle (rad), and how it changes as the pelvis moves
// forward, to the left (rad/m), the feet staying where they are; the plan's balance per sample.
struct GaitTables {
  std::vector<std::vector<double>> tracks, shift_x, shift_y;
  std::vector<GaitPoint> points;
  // 1/s, the linear inverted pendulum's sqrt(g / the CoM's height) (the walk's tables carry it)
  double pendulum_frequency = 0;
};

// Every joint's positions and velocities along samples every `dt` s: a cubic Hermite through
// them, the slopes their central differences, the first given; `length` samples and two more
// (the slope at the last needs the one after it). [RT] sample().
class SampledTracks {
 public:
  SampledTracks(const std::vector<std::vector<double>>& tracks, std::vector<double> first_slope,
                std::size_t length, double dt);
  double length_s() const noexcept { return static_cast<double>(length_) * dt_; }
  void sample(double time, std::span<double> position, std::span<double> velocity) const noexcept;

 private:
  std::vector<std::vector<double>> tracks_;  // per joint, length + 2 samples
  std::vector<double> first_slope_;          // rad per sample
  std::size_t length_;
  double dt_;
};

// A restart from the stop's hold: per joint the hold's integral gain (1/s; none or 0: not
// corrected), and how long the robot stands in the hold before the lead-in plays again.
struct GaitRestart {
  std::vector<double> hold_integral;
  double standing_s = 0;
};

class GaitMotion final : public CyclicMotion {
 public:
  // `walk`: the lead-in's `lead_in` samples, then the stride's `stride` and one more (the next
  // stride's first); `stop`: the stop steps' `stop` samples from the stride's first, then two at
  // rest in the lead-in's first posture; every `dt` s.
  GaitMotion(const GaitTables& walk, const GaitTables& stop, std::size_t lead_in,
             std::size_t stride, std::size_t stop_samples, double dt, GaitRestart restart = {});

  void sample(double phase, std::span<double> position,
              std::span<double> velocity) const noexcept override;
  void sample_acceleration(double phase, std::span<double> acceleration) const noexcept override;
  double lead_in_s() const noexcept override { return lead_in_.length_s(); }
  void sample_lead_in(double time, std::span<double> position,
                      std::span<double> velocity) const noexcept override {
    lead_in_.sample(time, position, velocity);
  }
  double lead_out_s() const noexcept override { return lead_out_.length_s(); }
  double restart_standing_s() const noexcept override { return restart_.standing_s; }
  // [RT] The stop's hold's integral gain of `joint` (1/s, 0: its set-point is not corrected).
  double hold_integral(std::size_t joint) const noexcept {
    return joint < restart_.hold_integral.size() ? restart_.hold_integral[joint] : 0.0;
  }
  void sample_lead_out(double time, std::span<double> position,
                       std::span<double> velocity) const noexcept override {
    lead_out_.sample(time, position, velocity);
  }

  // [RT] The plan's balance at `phase` of a stride, or where `at` is (its lead-in's or lead-out's
  // time, else its phase).
  GaitPoint planned(double phase) const noexcept;
  GaitPoint planned(const Setpoints& at) const noexcept;
  // The plan's linear inverted pendulum's sqrt(g / the CoM's height), 1/s.
  double pendulum_frequency() const noexcept { return pendulum_frequency_; }
  // [RT] The joints' angles change for the pelvis moved by (dx, dy) m at `at`'s sample: the legs'
  // Jacobian, solved when the motion was loaded.
  void shift(const Setpoints& at, double dx, double dy, std::span<double> change) const noexcept;

 private:
  // Interpolated between the samples `first` .. `last` of points_.
  GaitPoint point_at(double sample, std::size_t first, std::size_t last) const noexcept;

  KeyframedMotion stride_;
  SampledTracks lead_in_;
  SampledTracks lead_out_;
  // The walk's samples (lead-in and stride, up to walk_last_), then the stop's.
  std::vector<GaitPoint> points_;
  std::vector<std::vector<double>> shift_x_, shift_y_;
  std::size_t lead_in_samples_;
  std::size_t stride_samples_;
  std::size_t walk_last_;
  std::size_t stop_samples_;
  double dt_;
  double pendulum_frequency_;
  GaitRestart restart_;
};

}  // namespace jointd::motion
