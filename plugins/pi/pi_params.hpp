// The PI controller's declared parameters and their mapping onto PiSettings. The declarations are
// the single source for validation, defaults and the generated parameter table.
#pragma once

#include <jointd/controller_abi.h>
#include <jointd/param_decls.hpp>

#include <cstddef>
#include <span>

#include "pi_loop.hpp"

namespace jointd::pi {

inline constexpr const char* kAntiWindupChoices[] = {"back_calculation", "conditional", "none",
                                                     nullptr};

// Defaults suit a 24 V DC motor through a 156:1 gearbox (about 4.5 V per rad/s of joint speed
// in back-EMF): Kp of twice that, an integral time Kp/Ki of 0.2 s, and a tracking time 1/Kt of
// 50 ms, short enough that a stall leaves no overshoot behind. The daemon's joint configuration
// overrides them per joint.
inline constexpr auto kPiParams = plugin::declare_params({
    {"kp", JOINTD_PARAM_DOUBLE, "V/(rad/s)", 0.0, 100.0, 10.0,
     "proportional gain on the velocity error", nullptr, JOINTD_PARAM_RUNTIME},
    {"ki", JOINTD_PARAM_DOUBLE, "V/rad", 0.0, 2000.0, 50.0,
     "integral gain; the integral is stored multiplied by it, so changing it causes no bump",
     nullptr, JOINTD_PARAM_RUNTIME},
    {"output_limit", JOINTD_PARAM_DOUBLE, "V", 0.0, 48.0, 24.0,
     "symmetric clamp of the motor command, normally the supply voltage", nullptr,
     JOINTD_PARAM_RUNTIME | JOINTD_PARAM_LIMIT},
    {"anti_windup", JOINTD_PARAM_ENUM, "", 0.0, plugin::last_choice(kAntiWindupChoices), 0.0,
     "integrator behaviour while the output is clamped", kAntiWindupChoices, JOINTD_PARAM_RUNTIME},
    {"tracking_gain", JOINTD_PARAM_DOUBLE, "1/s", 0.0, 1000.0, 20.0,
     "back-calculation: rate at which the clamped excess drains from the integral", nullptr,
     JOINTD_PARAM_RUNTIME},
});

// Positions in the parameter vector.
inline constexpr std::size_t kKp = plugin::param_index(kPiParams, "kp");
inline constexpr std::size_t kKi = plugin::param_index(kPiParams, "ki");
inline constexpr std::size_t kOutputLimit = plugin::param_index(kPiParams, "output_limit");
inline constexpr std::size_t kAntiWindup = plugin::param_index(kPiParams, "anti_windup");
inline constexpr std::size_t kTrackingGain = plugin::param_index(kPiParams, "tracking_gain");

// pi_settings_from casts a choice's index to its enumerator.
static_assert(plugin::choice_is(kAntiWindupChoices, "back_calculation",
                                AntiWindup::kBackCalculation));
static_assert(plugin::choice_is(kAntiWindupChoices, "conditional", AntiWindup::kConditional));
static_assert(plugin::choice_is(kAntiWindupChoices, "none", AntiWindup::kNone));

// values: one entry per declaration, within its declared range (checked by the plugin adapter).
PiSettings pi_settings_from(std::span<const double> values) noexcept;

}  // namespace jointd::pi
