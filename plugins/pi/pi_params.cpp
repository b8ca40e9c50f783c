#include "pi_params.hpp"

#include <array>
#include <cmath>

namespace jointd::pi {
namespace {

constexpr const char* kAntiWindupChoices[] = {"back_calculation", "conditional", "none", nullptr};

// Defaults suit a 24 V DC motor through a 156:1 gearbox (about 4.5 V per rad/s of joint speed
// in back-EMF): Kp of twice that, an integral time Kp/Ki of 0.2 s, and a tracking time 1/Kt of
// 50 ms, short enough that a stall leaves no overshoot behind. The daemon's joint configuration
// overrides them per joint.
constexpr std::array<jointd_param_decl, kPiParamCount> kDecls{{
    {"kp", JOINTD_PARAM_DOUBLE, "V/(rad/s)", 0.0, 100.0, 10.0,
     "proportional gain on the velocity error", nullptr, JOINTD_PARAM_RUNTIME},
    {"ki", JOINTD_PARAM_DOUBLE, "V/rad", 0.0, 2000.0, 50.0,
     "integral gain; the integral is stored multiplied by it, so changing it causes no bump",
     nullptr, JOINTD_PARAM_RUNTIME},
    {"output_limit", JOINTD_PARAM_DOUBLE, "V", 0.0, 48.0, 24.0,
     "symmetric clamp of the motor command, normally the supply voltage", nullptr,
     JOINTD_PARAM_RUNTIME | JOINTD_PARAM_LIMIT},
    {"anti_windup", JOINTD_PARAM_ENUM, "", 0.0, 2.0, 0.0,
     "integrator behaviour while the output is clamped", kAntiWindupChoices, JOINTD_PARAM_RUNTIME},
    {"tracking_gain", JOINTD_PARAM_DOUBLE, "1/s", 0.0, 1000.0, 20.0,
     "back-calculation: rate at which the clamped excess drains from the integral", nullptr,
     JOINTD_PARAM_RUNTIME},
}};

}  // namespace

std::span<const jointd_param_decl> pi_param_decls() noexcept {
  return kDecls;
}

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
