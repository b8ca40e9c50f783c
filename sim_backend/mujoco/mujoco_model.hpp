// config/guroo.urdf as MuJoCo compiles it, with what MuJoCo needs beside the URDF added at load —
// never a second model kept by hand. MuJoCo compiles the URDF (a <mujoco><compiler/></mujoco>
// element injected: every link a body, no visuals); the MJCF it saves gets the floor, the contact
// pairs (foot spheres against the floor only), a motor per HAL joint, a massless body per payload
// link and the options (step, gravity, joint limits left to the shared joint stops); that XML is
// compiled from a virtual file, and the URDF's values are copied back over the MJCF's six-digit
// ones, so both engines see the same numbers.
#pragma once

#include "../src/sim_parameters.hpp"

#include <mujoco/mujoco.h>

#include <memory>
#include <vector>

namespace jointd::sim::mujoco {

struct ModelDeleter {
  void operator()(mjModel* model) const noexcept { mj_deleteModel(model); }
};
using ModelPointer = std::unique_ptr<mjModel, ModelDeleter>;

struct CompiledRobot {
  ModelPointer model;
  std::vector<int> link_body;                    // per description link
  std::vector<std::vector<int>> sphere_geom;     // per description link, per contact sphere
  std::vector<std::vector<int>> payload_bodies;  // per payload event, a body per link it loads
  std::vector<double> payload_mass;              // per payload event, kg per body
  std::vector<int> joint_actuator;               // per HAL joint
  int floor_geom = -1;
};

// Throws settings::ConfigError naming config.robot.file and MuJoCo's reason when MuJoCo refuses
// the model.
CompiledRobot compile_robot(const SimConfig& config);

}  // namespace jointd::sim::mujoco
