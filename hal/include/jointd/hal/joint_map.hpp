// The part of the `hal` section every backend shares: which backend, the joint-loop period, the
// motor boards and the joint map (joint name -> board, channel, actuator kind, limits).
//
//   hal:
//     backend: sim                # sim | mock | socketcan
//     period_s: 0.004
//     boards: 6
//     urdf: ../guroo.urdf         # the robot's model, for every part that needs it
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
#include <jointd/settings/fields.hpp>

#include <array>
#include <cstddef>
#include <filesystem>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

namespace jointd::hal {

inline constexpr std::uint8_t kDcMotorChannels = 3;
inline constexpr std::uint8_t kServoChannels = 6;

inline constexpr double kLargestVoltage = 1000.0;  // V: guards against a unit slip (mV), not a spec
inline constexpr double kLargestAngle = 100.0;     // rad

struct HalConfig {
  std::string backend;
  double period_s = 0;
  std::size_t boards = 0;
  std::filesystem::path urdf;  // empty = no model of the robot
  std::vector<JointInfo> joints;

  static constexpr auto fields() {
    using S = HalConfig;
    using settings::required;
    return std::tuple{
        required(settings::text("backend", &S::backend,
                                "`sim` (Simbody), `mujoco`, `mock`, `socketcan`, `can_sim`")),
        required(settings::number("period_s", &S::period_s, 1e-4, 1.0, "s",
                                  "the joint loop's period (0.004 for GuRoo)")),
        required(settings::number("boards", &S::boards, 1, 255, "", "motor boards on the bus")),
        settings::text("urdf", &S::urdf,
                       "the robot's URDF (relative to the file that sets it), named once for "
                       "all that use it: the model the `sim` and `mujoco` backends build "
                       "(required there), the balance estimate's chains to the feet's load "
                       "cells, a gait motion's legs, the live view's link poses and 3D model; "
                       "empty = none of them"),
    };
  }
};

// Why the keys that named the URDF before `hal.urdf` (hal.sim.model, balance.urdf,
// daemon.foxglove.urdf) are refused.
inline constexpr std::string_view kUrdfNamedOnce =
    "the robot's URDF is named once, for the simulator, the balance estimate and the live view";

inline constexpr std::array kHalExtraKeys{
    settings::ExtraKey{"joints", "list of maps", "", "the joint map: `hal.joints[]` below"},
    settings::ExtraKey{"sim", "map", "", "the `sim` and `mujoco` backends: `hal.sim` below"},
    settings::ExtraKey{"mock", "map", "", "the `mock` backend: `hal.mock` below"},
    settings::ExtraKey{"socketcan", "map", "",
                       "the CAN host of `socketcan` and `can_sim`: `hal.socketcan` below"},
    settings::ExtraKey{"can_sim", "map", "", "the `can_sim` backend: `hal.can_sim` below"},
};

// `hal.joints[]`: a joint's entry. The board, the channel and the command limit are checked
// against the boards and the actuator when read; these ranges are the widest.
constexpr auto declared_fields(const JointInfo*) {
  using S = JointInfo;
  using settings::required;
  return std::tuple{
      required(settings::text("name", &S::name,
                              "as the URDF, the motions and the `joints` section name it")),
      required(settings::number("board", &S::board, 0, 254, "", "its motor board, below `boards`")),
      required(settings::number("channel", &S::channel, 0, kServoChannels - 1, "",
                                "on that board: 0..2 on a DC-motor board, 0..5 on a servo board")),
      required(settings::choice("actuator", &S::actuator,
                                std::array<std::string_view, 2>{"dc_motor", "servo"},
                                "a DC motor (commanded in volts) or a position servo (commanded "
                                "in radians of target)")),
      required(settings::positive("command_limit", &S::command_limit, kLargestVoltage, "V or rad",
                                  "the largest command: volts for a DC motor, radians (at most "
                                  "100) of position target for a servo")),
  };
}

inline constexpr std::array kJointExtraKeys{
    settings::ExtraKey{"range", "[min, max] rad, min < max, each -100 .. 100", "required",
                       "the joint's range, within the model's limits"},
};

// Parses and validates the shared keys of the `hal` section. Backend sections (sim, mock,
// socketcan, can_sim) are left to their backends; any other key is refused.
HalConfig parse_hal_config(const settings::ConfigSource& source);

}  // namespace jointd::hal
