#include "core/recovery_blend.hpp"

#include <cmath>

namespace jointd::core {

RecoveryBlend::RecoveryBlend(std::size_t joints, std::uint32_t ticks)
    : lost_(joints, 0), from_(joints, 0.0), left_(joints, 0), ticks_(ticks) {}

std::uint32_t RecoveryBlend::ticks_for(double blend_s, double trajectory_period) noexcept {
  return static_cast<std::uint32_t>(std::llround(blend_s / trajectory_period));
}

}  // namespace jointd::core
