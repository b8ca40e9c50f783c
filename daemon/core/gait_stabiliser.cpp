#include "core/gait_stabiliser.hpp"

#include <algorithm>
#include <cmath>

#include "core/recovery_blend.hpp"

namespace jointd::core {

GaitStabiliser::GaitStabiliser(const motion::Trajectory& motions,
                               const StabiliserSettings& settings, std::size_t joints)
    : settings_(settings), change_(joints, 0.0), hold_(joints, 0.0) {
  for (std::size_t m = 0; m < motions.motion_count(); ++m) {
    gaits_.push_back(dynamic_cast<const motion::GaitMotion*>(&motions.motion_at(m)));
  }
}

void GaitStabiliser::tick(std::size_t current, const motion::Setpoints& setpoints,
                          const balance::BalanceSample* balance, double dt) noexcept {
  const motion::GaitMotion* gait = current < gaits_.size() ? gaits_[current] : nullptr;
  const bool walking = setpoints.cyclic || setpoints.lead_in >= 0 || setpoints.lead_out >= 0;
  walking_ = gait != nullptr && walking;
  if (walking_) plan_ = gait->planned(setpoints);
  if (!settings_.enabled || !walking_) {
    active_ = false;
    shift_ = {};
    error_ = {};
    return;
  }
  const motion::GaitPoint& plan = plan_;
  const double leak = dt / settings_.leak_s;
  shift_.x -= leak * shift_.x;
  shift_.y -= leak * shift_.y;
  if (balance != nullptr && balance->valid) {
    error_ = {balance->cop.x - plan.zmp_x, balance->cop.y - plan.zmp_y};
    shift_.x += settings_.zmp_gain * error_.x * dt;
    shift_.y += settings_.zmp_gain * error_.y * dt;
  }
  const double limit = settings_.max_shift;
  const double asked = std::max(std::abs(shift_.x), std::abs(shift_.y));
  const bool saturated = asked > limit;
  shift_ = {std::clamp(shift_.x, -limit, limit), std::clamp(shift_.y, -limit, limit)};
  // The stop's stand takes a share falling to none: the held posture after it is the plan's.
  gait->shift(setpoints, shift_.x * plan.stabilised, shift_.y * plan.stabilised, change_);
  active_ = true;
  corrected_.fetch_add(1, std::memory_order_relaxed);
  if (saturated) {
    saturated_.fetch_add(1, std::memory_order_relaxed);
    ++unreported_ticks_;
    unreported_largest_ = std::max(unreported_largest_, asked);
  }
}

void GaitStabiliser::correct_hold(std::size_t current, const motion::Setpoints& setpoints,
                                  std::span<const hal::JointState> joints, bool held,
                                  bool following, double dt) noexcept {
  const motion::GaitMotion* gait = current < gaits_.size() ? gaits_[current] : nullptr;
  if (held && gait != nullptr && !following) {
    if (!holding_) {  // each hold from none
      std::fill(hold_.begin(), hold_.end(), 0.0);
      held_s_ = 0;
    }
    holding_ = correcting_ = true;
    hold_gait_ = gait;
    hold_share_ = 1;
    held_s_ += dt;
    if (held_s_ > gait->restart_standing_s()) return;  // then held
    for (std::size_t j = 0; j < hold_.size() && j < joints.size(); ++j) {
      const double gain = gait->hold_integral(j);
      if (gain > 0 && joints[j].valid && std::isfinite(joints[j].position)) {
        hold_[j] += gain * dt * (setpoints.position[j] - joints[j].position);
      }
    }
    return;
  }
  if (holding_) fading_s_ = 0;  // the hold's first tick after
  holding_ = false;
  if (!correcting_) return;
  fading_s_ += dt;
  const double lead_in = hold_gait_->lead_in_s();
  hold_share_ = lead_in > 0 ? 1 - smoothstep(std::min(1.0, fading_s_ / lead_in)) : 0;
  if (following || hold_share_ <= 0) {
    correcting_ = false;
    std::fill(hold_.begin(), hold_.end(), 0.0);
  }
}

bool GaitStabiliser::take_saturation(std::uint32_t& ticks, double& largest) noexcept {
  if (unreported_ticks_ == 0) return false;
  ticks = unreported_ticks_;
  largest = unreported_largest_;
  unreported_ticks_ = 0;
  unreported_largest_ = 0;
  return true;
}

}  // namespace jointd::core
