// The GuRoo's multibody dynamics: a Simbody system built from the robot description, stepped by a
// linearly implicit Euler method of our own (see plant.cpp for why). No Simbody types here, and
// C++17 like plant.cpp: Simbody 3.7's headers do not compile as C++20.
#pragma once

#include "sim_parameters.hpp"

#include <array>
#include <cstddef>
#include <memory>
#include <vector>

namespace jointd::sim {

struct PlantDrive {
  double command = 0;    // V for a DC motor, rad target for a servo
  bool powered = false;  // false: the drive is off (open bridge, limp servo)
};

struct BasePose {
  Vec3 position{};  // m, pelvis origin in the world
  double roll = 0;  // rad, body-fixed x of a z-y-x sequence
  double pitch = 0;
  double yaw = 0;
};

class Plant {
 public:
  // Builds one Simbody system per payload the events will attach (the robot alone first), so a
  // payload event later costs no allocation. Throws std::logic_error if its own dynamics
  // operators disagree with Simbody's on this model (checked once, at a scrambled state).
  explicit Plant(const SimConfig& config);
  ~Plant();
  Plant(const Plant&) = delete;
  Plant& operator=(const Plant&) = delete;

  // Joint angles per joint of config.drives, zero velocities. A free robot is placed with its first
  // foot level and its lowest contact sphere touching the floor; a fixed one hangs at base_height.
  void place(const std::vector<double>& joint_positions);

  // Advances by `dt` in config.substeps steps with the drives held. false if the integration
  // broke down (not finite, or the system matrix lost definiteness): the plant is then unusable.
  [[nodiscard]] bool step(double dt, const std::vector<PlantDrive>& drives) noexcept;

  // Payload of the k-th payload event (0 = none); the state carries over.
  void carry_payload(std::size_t variant) noexcept;
  void set_friction(double static_friction, double dynamic_friction) noexcept;
  // A force on a link's centre of mass until cleared (zero force).
  void set_push(std::size_t link, const Vec3& force) noexcept;

  double time() const noexcept;
  double joint_position(std::size_t joint) const noexcept;
  double joint_velocity(std::size_t joint) const noexcept;
  // The actuator's torque and current at the end of the last step (or at placement).
  double actuator_torque(std::size_t joint) const noexcept;
  double actuator_current(std::size_t joint) const noexcept;
  BasePose base() const noexcept;
  // The normal force (N, >= 0) of a foot's contact sphere against the floor at the end of the
  // last step (or at placement): what the feet's load cells measure. Feet are the description's
  // links with spheres, in link order; spheres in the order of the link's.
  double sphere_normal_force(std::size_t foot, std::size_t sphere) const noexcept;
  double total_mass() const noexcept;
  // Kinetic energy of links and reflected rotors; gravitational potential above z = 0.
  std::array<double, 2> kinetic_and_potential_energy() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace jointd::sim
