#include "balance/balance_estimator.hpp"

#include <cmath>
#include <stdexcept>

namespace jointd::balance {
namespace {

std::array<double, 3> transform(const Pose& pose, const std::array<double, 3>& p) noexcept {
  const auto& r = pose.rotation;
  const auto& t = pose.translation;
  return {r[0] * p[0] + r[1] * p[1] + r[2] * p[2] + t[0],
          r[3] * p[0] + r[4] * p[1] + r[5] * p[2] + t[1],
          r[6] * p[0] + r[7] * p[1] + r[8] * p[2] + t[2]};
}

// The base's attitude without its heading: R = Ry(pitch) Rx(roll), base frame to ground frame.
Pose levelling(const hal::BaseState& base) noexcept {
  const double cr = std::cos(base.roll), sr = std::sin(base.roll);
  const double cp = std::cos(base.pitch), sp = std::sin(base.pitch);
  return Pose{{cp, sp * sr, sp * cr, 0, cr, -sr, -sp, cp * sr, cp * cr}, {0, 0, 0}};
}

}  // namespace

BalanceEstimator::BalanceEstimator(std::span<const hal::FootInfo> feet,
                                   std::unique_ptr<FootKinematics> kinematics, std::size_t joints,
                                   const BalanceSettings& settings)
    : feet_(feet.begin(), feet.end()),
      kinematics_(std::move(kinematics)),
      settings_(settings),
      angles_(joints, 0.0) {
  if (feet_.size() > kMaxFeet) throw std::invalid_argument("the balance estimate takes 4 feet");
  if (!kinematics_ || kinematics_->feet() != feet_.size())
    throw std::invalid_argument("the feet's kinematics does not place every foot");
  for (const hal::FootInfo& foot : feet_) {
    if (foot.cells > hal::kMaxFootCells)
      throw std::invalid_argument("foot " + foot.name + " has more cells than the HAL carries");
  }
}

const BalanceSample& BalanceEstimator::update(std::span<const hal::JointState> joints,
                                              const hal::BaseState& base,
                                              std::span<const hal::FootState> feet) noexcept {
  sample_ = BalanceSample{};
  sample_.feet = feet_.size();
  if (!base.valid || feet.size() < feet_.size() || joints.size() < angles_.size()) return sample_;
  for (std::size_t j = 0; j < angles_.size(); ++j) angles_[j] = joints[j].position;
  kinematics_->foot_poses(angles_, std::span(poses_.data(), feet_.size()));
  const Pose level = levelling(base);
  std::size_t points = 0;
  double sum_x = 0, sum_y = 0;
  for (std::size_t f = 0; f < feet_.size(); ++f) {
    const hal::FootInfo& info = feet_[f];
    const hal::FootState& state = feet[f];
    if (!state.valid) return sample_;  // a foot unmeasured: no balance to tell
    double load = 0, foot_x = 0, foot_y = 0;
    for (std::size_t c = 0; c < info.cells; ++c) {
      const auto p = transform(level, transform(poses_[f], info.cell_position[c]));
      const double force = state.force[c];
      load += force;
      foot_x += force * p[0];
      foot_y += force * p[1];
      if (points < support_points_.size()) support_points_[points] = {p[0], p[1]};
      ++points;
    }
    sample_.foot_load[f] = load;
    const auto origin = transform(level, poses_[f].translation);
    sample_.foot_origin[f] = {origin[0], origin[1]};
    if (load < settings_.min_foot_load_n) {
      points -= info.cells;  // an unloaded foot supports nothing
      continue;
    }
    sample_.foot_loaded[f] = true;
    sample_.foot_cop[f] = {foot_x / load, foot_y / load};
    sample_.load += load;
    sum_x += foot_x;
    sum_y += foot_y;
  }
  if (sample_.load <= 0) return sample_;
  if (std::array<double, 3> com{}; centre_of_mass_ && kinematics_->centre_of_mass(angles_, com)) {
    const auto levelled = transform(level, com);
    sample_.com = {levelled[0], levelled[1]};
    sample_.com_valid = true;
  }
  sample_.cop = {sum_x / sample_.load, sum_y / sample_.load};
  support_.build(std::span(support_points_.data(), points));
  sample_.margin = support_.margin(sample_.cop);
  sample_.support_centre = support_.centre();
  sample_.valid = true;
  return sample_;
}

}  // namespace jointd::balance
