// The model itself: the joints the HAL config names, GuRoo's mass, and that the other readers
// of the one URDF (check_urdf, MuJoCo) accept it and see the same robot.
#include <gtest/gtest.h>
#include <mujoco/mujoco.h>

#include <cstdlib>

#include "sim_rig.hpp"

namespace jointd::sim::test {
namespace {

const std::string kUrdf = JOINTD_SOURCE_DIR "/config/guroo.urdf";

TEST(GurooModel, Has21ActuatedJointsNamedInTheConfigAndWeighs35Kg) {
  SimRig rig;
  const auto joints = rig.backend().joints();
  ASSERT_EQ(joints.size(), 21u);
  std::size_t motors = 0;
  for (const hal::JointInfo& joint : joints)
    motors += joint.actuator == hal::ActuatorKind::kDcMotor;
  EXPECT_EQ(motors, 15u);
  const double mass = rig.backend().total_mass();
  std::cout << "GuRoo mass: " << mass << " kg\n";
  EXPECT_NEAR(mass, 35.0, 2.0);
}

TEST(GurooModel, StartsOnItsFeetAtTheConfiguredPosture) {
  SimRig rig;
  const hal::StateFrame& frame = rig.frame();
  EXPECT_TRUE(frame.base.valid);
  EXPECT_GT(frame.base.height, 0.7);  // pelvis of a 1.2 m robot, slightly crouched
  EXPECT_LT(frame.base.height, 0.8);
  const std::size_t knee = rig.joint("l_knee_pitch");
  EXPECT_NEAR(frame.joints[knee].position, 0.28, 1e-4);  // the encoder, within a count or two
  EXPECT_DOUBLE_EQ(rig.backend().joint_angle(knee), 0.28);
}

TEST(GurooModel, UnconfiguredBackendRefusesToArmAndReadsNothing) {
  const auto backend = make_sim_backend();
  std::string why;
  EXPECT_FALSE(jointd::hal::arm_now(*backend, why));
  EXPECT_EQ(why, "sim backend not configured");
  hal::StateFrame frame;
  frame.time = -1;
  backend->advance();
  backend->read(frame);
  EXPECT_EQ(frame.time, -1);
}

TEST(GurooModel, PassesCheckUrdf) {
  const std::string command = "check_urdf " + kUrdf + " > /dev/null";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
}

TEST(GurooModel, MujocoReadsTheSameRobot) {
  char error[1000] = "";
  mjModel* model = mj_loadXML(kUrdf.c_str(), nullptr, error, sizeof error);
  ASSERT_NE(model, nullptr) << error;
  EXPECT_EQ(model->nv, 27);  // a free base and 21 joints
  EXPECT_EQ(model->jnt_type[0], mjJNT_FREE);
  double mass = 0;
  for (int b = 0; b < model->nbody; ++b) mass += model->body_mass[b];
  SimRig rig;
  EXPECT_NEAR(mass, rig.backend().total_mass(), 1e-9);
  for (const hal::JointInfo& joint : rig.backend().joints()) {
    EXPECT_GE(mj_name2id(model, mjOBJ_JOINT, joint.name.c_str()), 0) << joint.name;
  }
  EXPECT_EQ(model->ngeom, 8);  // the contact spheres, four per foot
  mj_deleteModel(model);
}

}  // namespace
}  // namespace jointd::sim::test
