// update() runs at the telemetry rate on the daemon's main thread: it allocates nothing.
#include "kinematics/robot_model.hpp"

#include <gtest/gtest.h>

#include <allocation_counter.hpp>

#include <array>
#include <filesystem>

namespace jointd::kinematics {
namespace {

TEST(RobotModelAllocation, UpdateAllocatesNothing) {
  const RobotModel model =
      RobotModel::from_file(std::filesystem::path(JOINTD_SOURCE_DIR) / "config/guroo.urdf");
  const JointOrder order = model.order(model.joint_names());
  std::vector<FrameTransform> poses = model.frame_transforms();
  std::vector<double> positions(order.size(), 0.3);
  const test::AllocationScope scope;
  for (int i = 0; i < 10; ++i) {
    positions[3] = 0.1 * i;
    model.update(order, positions, {{0, 0, 0.78}, 0.01, 0.02, 0.03}, poses);
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_NE(poses[1].rotation.w, 1.0);  // the update did write
}

}  // namespace
}  // namespace jointd::kinematics

namespace jointd::kinematics {
namespace {

// The feet's poses and the body's centre of mass run on the RT thread, every tick: nothing
// allocated after construction.
TEST(RobotModelAllocation, FootPosesAllocateNothing) {
  const RobotModel model =
      RobotModel::from_file(std::filesystem::path(JOINTD_SOURCE_DIR) / "config/guroo.urdf");
  const std::vector<std::string> links{"l_foot", "r_foot"};
  const auto feet = model.foot_kinematics(links, model.order(model.joint_names()));
  std::vector<double> angles(model.joint_names().size(), 0.2);
  std::vector<balance::Pose> poses(2);
  const test::AllocationScope scope;
  for (int i = 0; i < 10; ++i) {
    angles[2] = 0.05 * i;
    feet->foot_poses(angles, poses);
  }
  std::array<double, 3> com{};
  for (int i = 0; i < 10; ++i) {
    angles[2] = 0.05 * i;
    EXPECT_TRUE(feet->centre_of_mass(angles, com));
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_NE(poses[0].translation[2], 0.0);
  EXPECT_NE(com[2], 0.0);
}

}  // namespace
}  // namespace jointd::kinematics
