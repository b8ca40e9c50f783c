#include <jointd/hal/joint_map.hpp>

namespace jointd::hal {

namespace {

constexpr double kLargestVoltage = 1000.0;  // V: guards against a unit slip (mV), not a spec
constexpr double kLargestAngle = 100.0;     // rad

JointInfo parse_joint(const settings::ConfigReader& entry, std::size_t boards) {
  entry.allow_only({"name", "board", "channel", "actuator", "command_limit", "range"});
  JointInfo joint;
  joint.name = entry["name"].text();
  if (joint.name.empty()) entry["name"].fail("expected a joint name, found ''");
  joint.actuator = entry["actuator"].choice({"dc_motor", "servo"}) == 0 ? ActuatorKind::kDcMotor
                                                                        : ActuatorKind::kServo;
  joint.board = static_cast<std::uint8_t>(entry["board"].integer(0, static_cast<long>(boards) - 1));
  const std::uint8_t channels =
      joint.actuator == ActuatorKind::kDcMotor ? kDcMotorChannels : kServoChannels;
  joint.channel = static_cast<std::uint8_t>(entry["channel"].integer(0, channels - 1));
  const bool motor = joint.actuator == ActuatorKind::kDcMotor;
  joint.command_limit = entry["command_limit"].number(0, motor ? kLargestVoltage : kLargestAngle);
  if (joint.command_limit <= 0) entry["command_limit"].fail("expected a limit above 0");
  const std::vector<double> range = entry["range"].numbers(2, -kLargestAngle, kLargestAngle);
  if (range[0] >= range[1]) entry["range"].fail("expected [min, max] with min < max");
  joint.position_min = range[0];
  joint.position_max = range[1];
  return joint;
}

}  // namespace

HalConfig parse_hal_config(const settings::ConfigSource& source) {
  const settings::ConfigReader hal(source);
  hal.allow_only(
      {"backend", "period_s", "boards", "joints", "sim", "mock", "socketcan", "can_sim"});
  HalConfig config;
  config.backend = hal["backend"].text();
  config.period_s = hal["period_s"].number(1e-4, 1.0);
  config.boards = static_cast<std::size_t>(hal["boards"].integer(1, 255));

  const settings::ConfigReader joints = hal["joints"];
  joints.require_sequence();
  if (joints.size() == 0) joints.fail("expected at least one joint");
  for (std::size_t i = 0; i < joints.size(); ++i) {
    const settings::ConfigReader entry = joints[i];
    JointInfo joint = parse_joint(entry, config.boards);
    for (const JointInfo& earlier : config.joints) {
      if (earlier.name == joint.name) entry["name"].fail("joint '" + joint.name + "' listed twice");
      if (earlier.board == joint.board && earlier.channel == joint.channel) {
        entry["channel"].fail("board " + std::to_string(joint.board) + " channel " +
                              std::to_string(joint.channel) + " is already joint '" + earlier.name +
                              "'");
      }
      if (earlier.board == joint.board && earlier.actuator != joint.actuator) {
        entry["actuator"].fail("board " + std::to_string(joint.board) + " already drives '" +
                               earlier.name + "', an actuator of the other kind");
      }
    }
    config.joints.push_back(std::move(joint));
  }
  return config;
}

}  // namespace jointd::hal
