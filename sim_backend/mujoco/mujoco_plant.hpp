// The Plant (../src/plant.hpp) on MuJoCo: the robot compiled by mujoco_model.hpp, the shared
// actuator laws applied as motor torques with their damping handed to MuJoCo's implicit-in-damping
// Euler step, the load cells from MuJoCo's contact forces.
#pragma once

#include "../src/plant.hpp"

#include <memory>

namespace jointd::sim::mujoco {

// Throws settings::ConfigError naming the model file and MuJoCo's reason when MuJoCo refuses it.
std::unique_ptr<Plant> make_mujoco_plant(const SimConfig& config);

}  // namespace jointd::sim::mujoco
