// The part of the `hal` section every backend shares: which backend, the joint-loop period, the
// motor boards and the joint map (joint name -> board, channel, actuator kind, limits).
//
//   hal:
//     backend: sim                # sim | mock | socketcan
//     period_s: 0.004
//     boards: 6
//     joints:
//       - {name: l_hip_pitch, board: 0, channel: 2, actuator: dc_motor, command_limit: 48.0,
//          range: [-0.6, 1.6]}
//     sim: {...}                  # one section per backend, read by that backend only
//
// A DC-motor board drives channels 0..2; a servo board drives channels 0..5 (GuRoo's board 5 is a
// servo board for the six arm servos). A board drives one kind of actuator. command_limit is the
// largest |command|: volts for a DC motor, radians of position target for a servo.
#pragma once

#include <jointd/hal/backend.hpp>
#include <jointd/settings/config_reader.hpp>

#include <cstddef>
#include <string>
#include <vector>

namespace jointd::hal {

inline constexpr std::uint8_t kDcMotorChannels = 3;
inline constexpr std::uint8_t kServoChannels = 6;

struct HalConfig {
  std::string backend;
  double period_s = 0;
  std::size_t boards = 0;
  std::vector<JointInfo> joints;
};

// Parses and validates the shared keys of the `hal` section. Backend sections (sim, mock,
// socketcan, can_sim) are left to their backends; any other key is refused.
HalConfig parse_hal_config(const settings::ConfigSource& source);

}  // namespace jointd::hal
