#include "pi_params.hpp"

namespace jointd::pi {

PiSettings pi_settings_from(std::span<const double> values) noexcept {
  return PiSettings{
      .kp = values[kKp],
      .ki = values[kKi],
      .output_limit = values[kOutputLimit],
      .anti_windup = static_cast<AntiWindup>(static_cast<int>(values[kAntiWindup])),
      .tracking_gain = values[kTrackingGain],
  };
}

}  // namespace jointd::pi
