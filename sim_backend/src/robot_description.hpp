// The robot as its URDF describes it, read with urdfdom and checked, in plain types: the one
// description the Simbody plant is built from (and the one MuJoCo reads in the bench).
//
// Accepted: a `world` link, one `floating` joint from it to the base link, and a tree of
// `revolute`, `continuous` and `fixed` joints below; every link but `world` with an <inertial>
// of positive mass and a physical inertia; <collision> geometry only as spheres (the foot
// contact model). Anything else is refused with "file:line: element 'name': what is wrong".
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace jointd::sim {

using Vec3 = std::array<double, 3>;
using Mat3 = std::array<double, 9>;  // row-major

enum class JointType : std::uint8_t { kFloating, kRevolute, kFixed };

struct ContactSphere {
  Vec3 center{};  // m, in the link frame
  double radius = 0;
};

struct LinkDescription {
  std::string name;
  int parent =
      -1;  // index of the parent link; -1 for the base link (its joint is the floating one)
  std::string joint;
  JointType joint_type = JointType::kFixed;
  Vec3 joint_xyz{};  // joint frame in the parent link frame; the link frame is the joint frame
  Mat3 joint_rotation{1, 0, 0, 0, 1, 0, 0, 0, 1};  //   at zero joint angle
  Vec3 axis{};                                     // unit, in the link frame (revolute)
  bool limited = false;
  double lower = 0;  // rad
  double upper = 0;
  double mass = 0;  // kg
  Vec3 com{};       // m, in the link frame
  Mat3 inertia{};   // kg·m² about the centre of mass, in the link frame
  std::vector<ContactSphere> spheres;
};

struct RobotDescription {
  std::string name;
  std::filesystem::path file;
  std::vector<LinkDescription> links;  // the base link first, every parent before its children

  double total_mass() const;
  // Index of the link named `name`, or links.size().
  std::size_t find_link(std::string_view name) const;
  // Index of the link whose parent joint is named `joint`, or links.size().
  std::size_t find_joint(std::string_view joint) const;
};

// Throws settings::ConfigError with the file, line and element when the model is unusable.
RobotDescription load_robot_description(const std::filesystem::path& urdf);

}  // namespace jointd::sim
