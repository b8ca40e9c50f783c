// The frames that stop every drive of a joint map: one command per board page without ARM, every
// channel the sentinel (DC drive off, servo hold where it is). A board takes any of them as a
// disarm, whatever sequence it last saw (docs/can-protocol.md). Built ahead of need, so a
// fatal-signal handler (SocketCanBackend::emergency_stop) and jointd-disarm, the unit's
// ExecStopPost, send the very same frames.
#pragma once

#include <linux/can.h>
#include <jointd/hal/joint_map.hpp>

#include <cstdint>
#include <vector>

namespace jointd::socketcan {

// Every page of every board `hal` has (a board with a servo joint has two pages), in identifier
// order, each with `sequence`.
std::vector<can_frame> disarm_frames(const hal::HalConfig& hal, std::uint8_t sequence = 0);

}  // namespace jointd::socketcan
