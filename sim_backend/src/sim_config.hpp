// The `hal.sim` section, as sim_fields.hpp declares it: every physical parameter of the simulated
// GuRoo (all required: the YAML is the one place they live) and the scenario.
#pragma once

#include <jointd/hal/backend.hpp>
#include <jointd/hal/joint_map.hpp>
#include <jointd/settings/config_reader.hpp>
#include <jointd/sim/foot_sensors.hpp>

#include "sim_fields.hpp"
#include "sim_parameters.hpp"

#include <span>

namespace jointd::sim {

// Parses `hal.sim`, loads the model of `hal.urdf` and checks it against the joint map; throws
// settings::ConfigError naming file:line:column and key path (or the model file and element).
SimConfig parse_sim_config(const settings::ConfigReader& hal, const hal::HalConfig& shared);

// The feet's load cells of `hal.sim.foot_sensors` (optional: an ideal sensor), and what they are:
// one cell per contact sphere of each link that has spheres, at the sphere's lowest point in the
// link frame (the contact point under its centre when the sole is level). Throws
// settings::ConfigError at the model for a foot with more spheres than hal::kMaxFootCells.
FootSensorSettings parse_foot_sensors(const settings::ConfigReader& hal);
std::vector<hal::FootInfo> foot_cells(const settings::ConfigReader& hal, const SimConfig& config,
                                      const FootSensorSettings& sensors);

}  // namespace jointd::sim
