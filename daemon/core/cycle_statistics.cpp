#include "core/cycle_statistics.hpp"

#include <algorithm>
#include <cmath>

namespace jointd::core {

CycleStatistics::CycleStatistics(std::size_t joints)
    : sum_sq_(joints, 0.0), max_abs_(joints, 0.0) {}

void CycleStatistics::begin(std::uint64_t cycle, const hal::BaseState& base,
                            std::uint32_t motion) noexcept {
  current_ = CycleRecord{};
  current_.cycle = cycle;
  current_.motion = motion;
  current_.min_height = base.valid ? base.height : 0;
  start_base_ = base;
}

void CycleStatistics::accumulate_gait(const motion::GaitPoint& plan) noexcept {
  // The stride's plan counts its steps on, and wraps back by one stride at the cycle's end.
  const auto step = static_cast<long>(std::floor(plan.step));
  if (last_step_ >= 0 && step > last_step_) current_.gait.steps += step - last_step_;
  last_step_ = step;
}

void CycleStatistics::accumulate(std::span<const jointd_joint_signals> signals,
                                 const hal::BaseState& base) noexcept {
  for (std::size_t j = 0; j < sum_sq_.size(); ++j) {
    const double error = signals[j].position_desired - signals[j].position_measured;
    sum_sq_[j] += error * error;
    max_abs_[j] = std::max(max_abs_[j], std::abs(error));
  }
  ++samples_;
  if (base.valid) {
    current_.max_tilt = std::max({current_.max_tilt, std::abs(base.roll), std::abs(base.pitch)});
    current_.min_height = std::min(current_.min_height, base.height);
  }
}

void CycleStatistics::accumulate_balance(const balance::BalanceSample& sample, double period,
                                         double near_edge, const motion::GaitPoint* plan) noexcept {
  if (!sample.valid) return;
  CycleBalance& b = current_.balance;
  b.min_margin = balance_samples_ == 0 ? sample.margin : std::min(b.min_margin, sample.margin);
  const bool single_support = plan != nullptr && plan->support != 0;
  if (plan == nullptr || single_support) {
    b.stance_min_margin =
        stance_samples_ == 0 ? sample.margin : std::min(b.stance_min_margin, sample.margin);
    ++stance_samples_;
  }
  if (single_support) {
    const double ex = sample.cop.x - plan->zmp_x, ey = sample.cop.y - plan->zmp_y;
    zmp_error_sq_ += ex * ex + ey * ey;
    ++zmp_samples_;
    current_.gait.zmp_measured_s += period;
  }
  b.measured_s += period;
  if (sample.margin < near_edge) b.near_edge_s += period;
  cop_sum_x_ += sample.cop.x;
  cop_sum_y_ += sample.cop.y;
  cop_sum_sq_ += sample.cop.x * sample.cop.x + sample.cop.y * sample.cop.y;
  ++balance_samples_;
}

bool CycleStatistics::close(double end_time, const hal::BaseState& base,
                            CycleRecord& out) noexcept {
  if (samples_ == 0) return false;
  out = current_;
  if (current_.gait.steps > 0 && start_base_.placed && base.placed) {
    out.gait.distance = std::hypot(base.x - start_base_.x, base.y - start_base_.y);
  }
  if (zmp_samples_ > 0) out.gait.zmp_error = std::sqrt(zmp_error_sq_ / zmp_samples_);
  out.end_time = end_time;
  out.joint_count = static_cast<std::uint32_t>(sum_sq_.size());
  for (std::size_t j = 0; j < sum_sq_.size(); ++j) {
    out.rms[j] = std::sqrt(sum_sq_[j] / samples_);
    out.max_abs[j] = max_abs_[j];
  }
  if (balance_samples_ > 0) {
    const double n = balance_samples_;
    const double mean_x = cop_sum_x_ / n, mean_y = cop_sum_y_ / n;
    out.balance.cop_excursion =
        std::sqrt(std::max(0.0, cop_sum_sq_ / n - mean_x * mean_x - mean_y * mean_y));
  }
  discard();
  return true;
}

void CycleStatistics::discard() noexcept {
  std::fill(sum_sq_.begin(), sum_sq_.end(), 0.0);
  std::fill(max_abs_.begin(), max_abs_.end(), 0.0);
  samples_ = 0;
  balance_samples_ = 0;
  stance_samples_ = 0;
  zmp_error_sq_ = 0;
  zmp_samples_ = 0;
  cop_sum_x_ = cop_sum_y_ = cop_sum_sq_ = 0;
}

void WalkTotals::add(const CycleGait& cycle) noexcept {
  sum_.distance += cycle.distance;
  sum_.steps += cycle.steps;
  sum_.zmp_measured_s += cycle.zmp_measured_s;
  error_sq_s_ += cycle.zmp_error * cycle.zmp_error * cycle.zmp_measured_s;
}

CycleGait WalkTotals::total() const noexcept {
  CycleGait out = sum_;
  if (out.zmp_measured_s > 0) out.zmp_error = std::sqrt(error_sq_s_ / out.zmp_measured_s);
  return out;
}

}  // namespace jointd::core
