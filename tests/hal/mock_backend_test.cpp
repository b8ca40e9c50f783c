#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <jointd/hal/mock_backend.hpp>

#include <cmath>
#include <vector>

namespace jointd::hal {
namespace {

class MockBackendTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = YAML::Load(
        "hal:\n"
        "  backend: mock\n"
        "  period_s: 0.004\n"
        "  boards: 2\n"
        "  joints:\n"
        "    - {name: knee, board: 0, channel: 0, actuator: dc_motor, command_limit: 24, "
        "range: [-3, 3]}\n"
        "    - {name: elbow, board: 1, channel: 0, actuator: servo, command_limit: 2, "
        "range: [0, 2]}\n"
        "  mock: {speed_per_volt: 0.1, time_constant_s: 0.02, amps_per_volt: 0.5}\n");
    backend_->configure({root_["hal"], "mock.yaml"});
    joints_.resize(2);
    boards_.resize(2);
    frame_ = StateFrame{0, joints_, boards_, {}, {}};
  }

  void tick(double knee_volts, double elbow_target, int periods) {
    for (int i = 0; i < periods; ++i) {
      const std::vector<double> commands{knee_volts, elbow_target};
      backend_->write({commands});
      backend_->advance();
    }
    backend_->read(frame_);
  }

  YAML::Node root_;
  std::unique_ptr<Backend> backend_ = make_mock_backend();
  std::vector<JointState> joints_;
  std::vector<BoardHealth> boards_;
  StateFrame frame_;
};

TEST_F(MockBackendTest, LockstepClockAndJointMap) {
  EXPECT_DOUBLE_EQ(backend_->period(), 0.004);
  ASSERT_EQ(backend_->joints().size(), 2u);
  EXPECT_EQ(backend_->joints()[1].actuator, ActuatorKind::kServo);
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*backend_, why));
  tick(0, 0, 250);
  EXPECT_NEAR(frame_.time, 1.0, 1e-12);
  EXPECT_TRUE(frame_.boards[0].armed);
  EXPECT_FALSE(frame_.base.valid);
}

TEST_F(MockBackendTest, MotorSpeedFollowsVoltageAndCurrentDecays) {
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*backend_, why));
  tick(10, 0, 1);
  EXPECT_GT(frame_.joints[0].current, 4.0);           // little back-EMF yet: most of 10 V * 0.5 A/V
  tick(10, 0, 100);                                   // 20 time constants
  EXPECT_NEAR(frame_.joints[0].velocity, 1.0, 1e-6);  // 0.1 rad/s per volt
  EXPECT_NEAR(frame_.joints[0].current, 0.0, 1e-5);
  EXPECT_NEAR(frame_.joints[0].position, 0.404 - 0.02, 0.01);  // 0.404 s at speed, less the lag
}

TEST_F(MockBackendTest, CommandsAreClampedAndJointsStopAtTheirRange) {
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*backend_, why));
  tick(1000, 5, 1000);
  EXPECT_DOUBLE_EQ(frame_.joints[0].position, 3.0);
  EXPECT_DOUBLE_EQ(frame_.joints[0].velocity, 0.0);
  EXPECT_NEAR(frame_.joints[1].position, 2.0, 1e-9);  // servo target clamped to the range
}

TEST_F(MockBackendTest, DisarmedIgnoresCommands) {
  tick(10, 1.5, 50);
  EXPECT_EQ(frame_.joints[0].position, 0.0);
  EXPECT_EQ(frame_.joints[1].position, 0.0);
  EXPECT_FALSE(frame_.boards[0].armed);
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*backend_, why));
  tick(0, 1.5, 200);
  EXPECT_NEAR(frame_.joints[1].position, 1.5, 1e-9);
  jointd::hal::disarm_now(*backend_);
  tick(0, 0.5, 200);
  EXPECT_NEAR(frame_.joints[1].position, 1.5, 1e-9);
}

TEST_F(MockBackendTest, HasNoFeetUnlessNamed) {
  EXPECT_TRUE(backend_->feet().empty());
}

TEST(MockBackend, NamedFeetStandWithTheWeightSharedByEveryCell) {
  const YAML::Node root = YAML::Load(
      "hal:\n"
      "  backend: mock\n"
      "  period_s: 0.004\n"
      "  boards: 1\n"
      "  joints:\n"
      "    - {name: knee, board: 0, channel: 0, actuator: dc_motor, command_limit: 24, "
      "range: [-3, 3]}\n"
      "  mock: {feet: [l_foot, r_foot], foot_cells: 3, weight_n: 300}\n");
  const auto backend = make_mock_backend();
  backend->configure({root["hal"], "mock.yaml"});
  ASSERT_EQ(backend->feet().size(), 2u);
  EXPECT_EQ(backend->feet()[1].name, "r_foot");
  EXPECT_EQ(backend->feet()[1].link, "r_foot");
  EXPECT_EQ(backend->feet()[0].cells, 3u);
  std::vector<JointState> joints(1);
  std::vector<FootState> feet(2);
  StateFrame frame{0, joints, {}, {}, feet};
  backend->advance();
  backend->read(frame);
  for (const FootState& foot : feet) {
    EXPECT_TRUE(foot.valid);
    for (std::size_t c = 0; c < 3; ++c) EXPECT_DOUBLE_EQ(foot.force[c], 50.0);
    EXPECT_EQ(foot.force[3], 0.0);
  }
}

TEST(MockBackend, RefusesToArmUnconfigured) {
  const auto backend = make_mock_backend();
  std::string why;
  EXPECT_FALSE(jointd::hal::arm_now(*backend, why));
  EXPECT_EQ(why, "mock backend not configured");
}

}  // namespace
}  // namespace jointd::hal
