#include "core/correction_handover.hpp"

#include <algorithm>

namespace jointd::core {

CorrectionHandover::CorrectionHandover(std::size_t joints, std::uint32_t ticks)
    : from_(joints, 0.0),
      offset_(joints, 0.0),
      measured_(joints, false),
      ticks_(std::max<std::uint32_t>(ticks, 1)),
      tick_(ticks_) {}

void CorrectionHandover::start(std::span<const jointd_joint_signals> signals) noexcept {
  for (std::size_t j = 0; j < from_.size(); ++j) {
    from_[j] = signals[j].position_correction;
    measured_[j] = false;
  }
  tick_ = 0;
}

double CorrectionHandover::apply(std::size_t joint, double correction) noexcept {
  if (tick_ >= ticks_) return correction;
  if (!measured_[joint]) {
    offset_[joint] = from_[joint] - correction;
    measured_[joint] = true;
  }
  const double x = static_cast<double>(tick_) / ticks_;
  const double faded = 1.0 - x * x * x * (10.0 - 15.0 * x + 6.0 * x * x);
  return correction + offset_[joint] * faded;
}

}  // namespace jointd::core
