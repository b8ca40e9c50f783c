#include "core/cycle_statistics.hpp"

#include <algorithm>
#include <cmath>

namespace jointd::core {

CycleStatistics::CycleStatistics(std::size_t joints)
    : sum_sq_(joints, 0.0), max_abs_(joints, 0.0) {}

void CycleStatistics::begin(std::uint64_t cycle, const hal::BaseState& base) noexcept {
  current_ = CycleRecord{};
  current_.cycle = cycle;
  current_.min_height = base.valid ? base.height : 0;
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

bool CycleStatistics::close(double end_time, CycleRecord& out) noexcept {
  if (samples_ == 0) return false;
  out = current_;
  out.end_time = end_time;
  out.joint_count = static_cast<std::uint32_t>(sum_sq_.size());
  for (std::size_t j = 0; j < sum_sq_.size(); ++j) {
    out.rms[j] = std::sqrt(sum_sq_[j] / samples_);
    out.max_abs[j] = max_abs_[j];
  }
  discard();
  return true;
}

void CycleStatistics::discard() noexcept {
  std::fill(sum_sq_.begin(), sum_sq_.end(), 0.0);
  std::fill(max_abs_.begin(), max_abs_.end(), 0.0);
  samples_ = 0;
}

}  // namespace jointd::core
