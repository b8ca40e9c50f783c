// The `sim` HAL backend: the GuRoo humanoid simulated in Simbody from config/guroo.urdf, behind
// the firmware-like interface of its motor boards (quantised encoders, current readings, CAN
// latency, sensor delay, lost frames) and the feet's load cells (foot_sensors.hpp). Lockstep
// clock: advance() simulates exactly one period.
// Same config and seed, same run, bit for bit. The `hal.sim` section is described in
// config/hal/guroo.yaml and docs/guroo-model.md.
//
// The `mujoco` backend (sim_backend/mujoco/) is the same robot, boards and sensors on MuJoCo.
//
// Beyond the HAL, it tells what only a simulator knows, for tests, benches and experiment logs;
// the daemon needs none of it to drive the robot.
#pragma once

#include <jointd/hal/backend.hpp>

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>

namespace jointd::sim {

// BoardHealth::fault_bits of every board once the physics has broken down (the plant stops).
inline constexpr std::uint32_t kFaultPlantDiverged = 1u << 0;

struct MechanicalEnergy {
  double kinetic = 0;    // J, links and reflected rotors
  double potential = 0;  // J, gravity, above z = 0
  double total() const { return kinetic + potential; }
};

class SimBackend : public hal::Backend {
 public:
  virtual double time() const = 0;        // s, simulated
  virtual double total_mass() const = 0;  // kg, robot plus any payload carried
  virtual MechanicalEnergy mechanical_energy() const = 0;
  virtual double joint_angle(std::size_t joint) const = 0;      // rad, true (not the encoder)
  virtual double actuator_torque(std::size_t joint) const = 0;  // N·m the actuator applies now
};

// The reference of `hal.sim` (Markdown tables, settings/field_table.hpp), as its one declaration
// (sim_fields.hpp) says: for docs/configuration.md.
std::string config_reference();

// The `sim` backend: Simbody.
std::unique_ptr<SimBackend> make_sim_backend();

}  // namespace jointd::sim
