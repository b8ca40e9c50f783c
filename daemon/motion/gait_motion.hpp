// A walk as a cyclic motion (docs/motions.md, "Gait"): the joints' paths of the steady stride,
// one cycle, as the periodic interpolant of the plan's samples, and the lead-in from standing into
// it as a sampled table, both solved when the motion is loaded (motion/gait_plan.hpp and the legs'
// inverse kinematics); the RT path only interpolates them. It carries the plan's ZMP and support
// alongside, for the balance statistics and the stabiliser.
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
};

class GaitMotion final : public CyclicMotion {
 public:
  // `tracks` per joint: the lead-in's `lead_in` samples, then the stride's `stride` and one more
  // (the next stride's first), every `dt` s; `points` the plan's balance at the same samples;
  // `shift_x`, `shift_y` per joint at the same samples: how its angle changes as the pelvis moves
  // forward, to the left (rad/m), the feet staying where they are.
  GaitMotion(const std::vector<std::vector<double>>& tracks, std::vector<GaitPoint> points,
             std::vector<std::vector<double>> shift_x, std::vector<std::vector<double>> shift_y,
             std::size_t lead_in, std::size_t stride, double dt);

  void sample(double phase, std::span<double> position,
              std::span<double> velocity) const noexcept override;
  void sample_acceleration(double phase, std::span<double> acceleration) const noexcept override;
  double lead_in_s() const noexcept override { return static_cast<double>(lead_in_) * dt_; }
  void sample_lead_in(double time, std::span<double> position,
                      std::span<double> velocity) const noexcept override;

  // [RT] The plan's balance at `phase` of a stride, or `time` s into the lead-in.
  GaitPoint planned(double phase) const noexcept;
  GaitPoint planned_lead_in(double time) const noexcept;
  // [RT] The joints' angles change for the pelvis moved by (dx, dy) m at the same sample: the
  // legs' Jacobian, solved when the motion was loaded. `lead_in` >= 0: at that time of the
  // lead-in, else at `phase`.
  void shift(double phase, double lead_in, double dx, double dy,
             std::span<double> change) const noexcept;

 private:
  GaitPoint point_at(double sample) const noexcept;

  KeyframedMotion stride_;
  std::vector<std::vector<double>> lead_in_tracks_;  // per joint, lead_in + 2 samples
  std::vector<GaitPoint> points_;
  std::vector<std::vector<double>> shift_x_, shift_y_;
  std::size_t lead_in_;
  std::size_t stride_samples_;
  double dt_;
};

}  // namespace jointd::motion
