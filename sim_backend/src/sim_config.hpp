// The `hal.sim` section: every physical parameter of the simulated GuRoo. All are required (the
// YAML is the one place they live); only the scenario keys (fixed_base, base_height,
// initial_posture, events, seed) are optional.
#pragma once

#include <jointd/hal/backend.hpp>
#include <jointd/settings/config_reader.hpp>

#include "sim_parameters.hpp"

#include <span>

namespace jointd::sim {

// Parses `hal.sim`, loads the model it names and checks it against the joint map; throws
// settings::ConfigError naming file:line:column and key path (or the model file and element).
SimConfig parse_sim_config(const settings::ConfigReader& hal,
                           std::span<const hal::JointInfo> joints);

}  // namespace jointd::sim
