// Where the feet are relative to the body, and the body's centre of mass, from the joint angles:
// the seam between the balance estimate and a kinematic model (daemon/kinematics implements it over
// the URDF in orocos-kdl).
#pragma once

#include <array>
#include <cstddef>
#include <span>

namespace jointd::balance {

// A rigid transform: p_parent = rotation * p_child + translation (rotation row-major).
struct Pose {
  std::array<double, 9> rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};
  std::array<double, 3> translation{};
};

class FootKinematics {
 public:
  virtual ~FootKinematics() = default;
  // How many feet foot_poses() fills: the feet it was built for, in their order.
  virtual std::size_t feet() const noexcept = 0;
  // [RT] Each foot link's pose in the base link's frame for these joint angles (rad, in the order
  // the model was built for). No allocation.
  virtual void foot_poses(std::span<const double> angles, std::span<Pose> out) const noexcept = 0;
  // [RT] The whole body's centre of mass in the base link's frame for these angles, from the
  // model's link masses; false (out untouched) where the model gives none. No allocation.
  virtual bool centre_of_mass(std::span<const double> angles,
                              std::array<double, 3>& out) const noexcept {
    (void)angles;
    (void)out;
    return false;
  }
};

}  // namespace jointd::balance
