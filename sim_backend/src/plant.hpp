// The GuRoo's multibody dynamics behind one interface, whichever engine steps it: Simbody
// (plant.cpp: its kinematics, a linearly implicit Euler step of our own) or MuJoCo
// (sim_backend/mujoco/). The simulator (simulator.hpp) drives both alike; the actuator laws both
// apply are actuators.hpp's. No engine's types here, and C++17 like plant.cpp: Simbody 3.7's
// headers do not compile as C++20.
#pragma once

#include "actuators.hpp"
#include "sim_parameters.hpp"

#include <array>
#include <cstddef>
#include <memory>
#include <vector>

namespace jointd::sim {

struct BasePose {
  Vec3 position{};  // m, pelvis origin in the world
  double roll = 0;  // rad, body-fixed x of a z-y-x sequence
  double pitch = 0;
  double yaw = 0;
};

class Plant {
 public:
  virtual ~Plant() = default;

  // Joint angles per joint of config.drives, zero velocities. A free robot is placed with its first
  // foot level and its lowest contact sphere touching the floor; a fixed one hangs at base_height.
  virtual void place(const std::vector<double>& joint_positions) = 0;

  // Advances by `dt` in config.substeps steps with the drives held. false if the integration
  // broke down (not finite, or the system matrix lost definiteness): the plant is then unusable.
  [[nodiscard]] virtual bool step(double dt, const std::vector<PlantDrive>& drives) noexcept = 0;

  // Payload of the k-th payload event (0 = none); the state carries over.
  virtual void carry_payload(std::size_t variant) noexcept = 0;
  virtual void set_friction(double static_friction, double dynamic_friction) noexcept = 0;
  // A force on a link's centre of mass until cleared (zero force).
  virtual void set_push(std::size_t link, const Vec3& force) noexcept = 0;

  virtual double time() const noexcept = 0;
  virtual double joint_position(std::size_t joint) const noexcept = 0;
  virtual double joint_velocity(std::size_t joint) const noexcept = 0;
  // The actuator's torque and current at the end of the last step (or at placement).
  virtual double actuator_torque(std::size_t joint) const noexcept = 0;
  virtual double actuator_current(std::size_t joint) const noexcept = 0;
  virtual BasePose base() const noexcept = 0;
  // The normal force (N, >= 0) of a foot's contact sphere against the floor at the end of the
  // last step (or at placement): what the feet's load cells measure. Feet are the description's
  // links with spheres, in link order; spheres in the order of the link's.
  virtual double sphere_normal_force(std::size_t foot, std::size_t sphere) const noexcept = 0;
  virtual double total_mass() const noexcept = 0;
  // Kinetic energy of links and reflected rotors; gravitational potential above z = 0.
  virtual std::array<double, 2> kinetic_and_potential_energy() const = 0;
};

// Simbody's plant. Builds one Simbody system per payload the events will attach (the robot alone
// first), so a payload event later costs no allocation. Throws std::logic_error if its own
// dynamics operators disagree with Simbody's on this model (checked once, at a scrambled state).
std::unique_ptr<Plant> make_simbody_plant(const SimConfig& config);

}  // namespace jointd::sim
