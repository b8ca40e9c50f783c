#include <jointd/hal/joint_map.hpp>
#include <jointd/settings/read_fields.hpp>

#include <tuple>

namespace jointd::hal {

namespace {

JointInfo parse_joint(const settings::ConfigReader& entry, std::size_t boards) {
  entry.allow_only(settings::declared_keys<JointInfo>({kJointExtraKeys[0].key}));
  constexpr auto fields = declared_fields(static_cast<const JointInfo*>(nullptr));
  JointInfo joint;
  settings::read_field(entry["name"], std::get<0>(fields), joint);
  if (joint.name.empty()) entry["name"].fail("expected a joint name, found ''");
  settings::read_field(entry["actuator"], std::get<3>(fields), joint);
  const bool motor = joint.actuator == ActuatorKind::kDcMotor;
  settings::read_field(entry["board"], settings::within(std::get<1>(fields), 0, boards - 1), joint);
  const std::uint8_t channels = motor ? kDcMotorChannels : kServoChannels;
  settings::read_field(entry["channel"], settings::within(std::get<2>(fields), 0, channels - 1),
                       joint);
  settings::read_field(
      entry["command_limit"],
      settings::within(std::get<4>(fields), 0, motor ? kLargestVoltage : kLargestAngle), joint);
  const std::vector<double> range = entry["range"].numbers(2, -kLargestAngle, kLargestAngle);
  if (range[0] >= range[1]) entry["range"].fail("expected [min, max] with min < max");
  joint.position_min = range[0];
  joint.position_max = range[1];
  return joint;
}

}  // namespace

HalConfig parse_hal_config(const settings::ConfigSource& source) {
  const settings::ConfigReader hal(source);
  HalConfig config;
  settings::read_fields(hal, config, kHalExtraKeys);
  if (!config.urdf.empty()) hal["urdf"].require_readable(config.urdf, "the robot's URDF");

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
