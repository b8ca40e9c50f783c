#include "core/recovery_blend.hpp"

#include <cmath>

namespace jointd::core {

RecoveryBlend::RecoveryBlend(std::size_t joints, std::uint32_t ticks)
    : lost_(joints, 0), from_(joints, 0.0), left_(joints, 0), ticks_(ticks) {}

std::uint32_t RecoveryBlend::ticks_for(double blend_s, double trajectory_period) noexcept {
  return static_cast<std::uint32_t>(std::llround(blend_s / trajectory_period));
}

bool RecoveryBlend::observe(std::size_t joint, bool valid, double position) noexcept {
  if (!valid) {
    lost_[joint] = 1;
  } else if (lost_[joint] != 0) {
    lost_[joint] = 0;
    from_[joint] = position;
    left_[joint] = ticks_;
  }
  return left_[joint] > 0;
}

void RecoveryBlend::apply(std::size_t joint, double& commanded, double& feedforward) noexcept {
  if (left_[joint] == 0) return;
  const double w = smoothstep(1.0 - static_cast<double>(left_[joint]) / ticks_);
  commanded = from_[joint] + w * (commanded - from_[joint]);
  feedforward *= w;
  --left_[joint];
}

}  // namespace jointd::core
