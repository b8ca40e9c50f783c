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
    reset_dcm();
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
    if (settings_.dcm_gain > 0 && estimate_dcm(*balance, plan, gait->pendulum_frequency(), dt)) {
      shift_.x -= settings_.dcm_gain * dcm_error_.x * dt;
      shift_.y -= settings_.dcm_gain * dcm_error_.y * dt;
      dcm_ticks_.fetch_add(1, std::memory_order_relaxed);
    }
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

// The CoM's error is taken against each loaded foot (the measured CoM less that ankle, against the
// plan's), weighted by the foot's share of the load: a loaded foot stands still, so the error's
// rate against it is the body's; a foot that lifts drops out smoothly as its load fades.
bool GaitStabiliser::estimate_dcm(const balance::BalanceSample& balance,
                                  const motion::GaitPoint& plan, double pendulum_frequency,
                                  double dt) noexcept {
  if (!balance.com_valid || balance.feet != 2 || pendulum_frequency <= 0 || balance.load <= 0) {
    reset_dcm();
    return false;
  }
  // The left foot is the one further left: the gait refuses a width that crosses the feet.
  const std::size_t left = balance.foot_origin[0].y >= balance.foot_origin[1].y ? 0 : 1;
  const std::array<std::size_t, 2> feet{left, 1 - left};
  const std::array<balance::Point, 2> planned{
      balance::Point{plan.com_from_left_x, plan.com_from_left_y},
      balance::Point{plan.com_from_right_x, plan.com_from_right_y}};
  balance::Point error, rate;
  double rate_weight = 0;
  for (std::size_t side = 0; side < 2; ++side) {
    const std::size_t f = feet[side];
    if (!balance.foot_loaded[f]) {
      com_error_known_[side] = false;
      continue;
    }
    const double weight = balance.foot_load[f] / balance.load;
    const balance::Point e{balance.com.x - balance.foot_origin[f].x - planned[side].x,
                           balance.com.y - balance.foot_origin[f].y - planned[side].y};
    error.x += weight * e.x;
    error.y += weight * e.y;
    if (com_error_known_[side]) {
      rate.x += weight * (e.x - com_error_[side].x) / dt;
      rate.y += weight * (e.y - com_error_[side].y) / dt;
      rate_weight += weight;
    }
    com_error_[side] = e;
    com_error_known_[side] = true;
  }
  if (rate_weight > 0) {
    rate = {rate.x / rate_weight, rate.y / rate_weight};
    const double share =
        com_velocity_known_ ? 1 - std::exp(-2 * M_PI * settings_.velocity_cutoff_hz * dt) : 1.0;
    com_velocity_.x += share * (rate.x - com_velocity_.x);
    com_velocity_.y += share * (rate.y - com_velocity_.y);
    com_velocity_known_ = true;
  }
  dcm_error_ = {error.x + com_velocity_.x / pendulum_frequency,
                error.y + com_velocity_.y / pendulum_frequency};
  return true;
}

void GaitStabiliser::reset_dcm() noexcept {
  dcm_error_ = {};
  com_error_known_ = {};
  com_velocity_ = {};
  com_velocity_known_ = false;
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
