#include <gtest/gtest.h>
#include <jointd/hal/joint_map.hpp>

#include <string>

namespace jointd::hal {
namespace {

const std::string kGurooConfig = JOINTD_SOURCE_DIR "/config/hal/guroo.yaml";

TEST(JointMap, GurooHas21JointsOnSixBoards) {
  const YAML::Node root = YAML::LoadFile(kGurooConfig);
  const HalConfig config = parse_hal_config({root["hal"], kGurooConfig});
  EXPECT_EQ(config.backend, "sim");
  EXPECT_DOUBLE_EQ(config.period_s, 0.004);
  EXPECT_EQ(config.boards, 6u);
  ASSERT_EQ(config.joints.size(), 21u);
  int motors = 0;
  for (const JointInfo& joint : config.joints) {
    if (joint.actuator == ActuatorKind::kDcMotor) {
      ++motors;
      EXPECT_LE(joint.board, 4) << joint.name;
      EXPECT_LE(joint.channel, 2) << joint.name;
    } else {
      EXPECT_EQ(joint.board, 5) << joint.name;
    }
    EXPECT_LT(joint.position_min, joint.position_max) << joint.name;
  }
  EXPECT_EQ(motors, 15);
  const JointInfo& knee = config.joints[3];
  EXPECT_EQ(knee.name, "l_knee_pitch");
  EXPECT_EQ(knee.board, 1);
  EXPECT_EQ(knee.channel, 0);
  EXPECT_EQ(knee.command_limit, 48.0);
}

std::string error_of(const std::string& joints) {
  const std::string text =
      "hal:\n  backend: mock\n  period_s: 0.004\n  boards: 6\n  joints:\n" + joints;
  const YAML::Node root = YAML::Load(text);
  try {
    parse_hal_config({root["hal"], "map.yaml"});
  } catch (const settings::ConfigError& e) {
    return e.what();
  }
  return "no error";
}

const std::string kKnee =
    "    - {name: knee, board: 1, channel: 0, actuator: dc_motor, command_limit: 24, range: [0, "
    "2]}\n";

TEST(JointMap, RefusesABoardThatIsNotAnInteger) {
  EXPECT_EQ(error_of(kKnee + "    - {name: hip, board: x, channel: 0, actuator: dc_motor, "
                             "command_limit: 24, range: [0, 2]}\n"),
            "map.yaml:7:26: hal.joints[1].board: expected an integer 0..5, found 'x'");
}

TEST(JointMap, RefusesTwoJointsOnOneChannel) {
  EXPECT_EQ(error_of(kKnee + "    - {name: hip, board: 1, channel: 0, actuator: dc_motor, "
                             "command_limit: 24, range: [0, 2]}\n"),
            "map.yaml:7:38: hal.joints[1].channel: board 1 channel 0 is already joint 'knee'");
}

TEST(JointMap, RefusesADuplicateName) {
  EXPECT_EQ(error_of(kKnee + "    - {name: knee, board: 1, channel: 1, actuator: dc_motor, "
                             "command_limit: 24, range: [0, 2]}\n"),
            "map.yaml:7:14: hal.joints[1].name: joint 'knee' listed twice");
}

TEST(JointMap, ChannelRangeDependsOnTheActuator) {
  EXPECT_EQ(error_of("    - {name: a, board: 0, channel: 3, actuator: dc_motor, command_limit: 24, "
                     "range: [0, 2]}\n"),
            "map.yaml:6:36: hal.joints[0].channel: expected an integer 0..2, found '3'");
  EXPECT_EQ(error_of("    - {name: a, board: 5, channel: 5, actuator: servo, command_limit: 2, "
                     "range: [0, 2]}\n"),
            "no error");
}

TEST(JointMap, RefusesMixedActuatorsOnOneBoard) {
  EXPECT_EQ(error_of(kKnee + "    - {name: arm, board: 1, channel: 1, actuator: servo, "
                             "command_limit: 2, range: [0, 2]}\n"),
            "map.yaml:7:51: hal.joints[1].actuator: board 1 already drives 'knee', an actuator of "
            "the other kind");
}

TEST(JointMap, RefusesAnEmptyOrInvertedRangeAndUnknownKeys) {
  EXPECT_EQ(error_of("    - {name: a, board: 0, channel: 0, actuator: dc_motor, command_limit: 24, "
                     "range: [2, 0]}\n"),
            "map.yaml:6:85: hal.joints[0].range: expected [min, max] with min < max");
  EXPECT_EQ(
      error_of("    - {name: a, board: 0, channel: 0, actuator: dc_motor, command_limit: 24, "
               "range: [0, 2], gain: 3}\n"),
      "map.yaml:6:99: hal.joints[0].gain: unknown key (expected one of: name, board, channel, "
      "actuator, command_limit, range)");
}

}  // namespace
}  // namespace jointd::hal
