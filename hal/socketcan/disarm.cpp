#include <jointd/can/codec.hpp>
#include <jointd/socketcan/disarm.hpp>

namespace jointd::socketcan {

std::vector<can_frame> disarm_frames(const hal::HalConfig& hal, std::uint8_t sequence) {
  std::vector<can::BoardKind> kinds(hal.boards, can::BoardKind::kDcMotor);
  for (const hal::JointInfo& joint : hal.joints) {
    if (joint.actuator == hal::ActuatorKind::kServo) kinds[joint.board] = can::BoardKind::kServo;
  }
  std::vector<can_frame> frames;
  for (std::uint8_t page = 0; page < can::kMaxPages; ++page) {
    for (std::size_t board = 0; board < kinds.size(); ++board) {
      if (page >= can::page_count(kinds[board])) continue;
      can::Command command;
      command.raw.fill(can::kCommandSentinel);
      command.sequence = sequence;
      command.flags = 0;
      frames.push_back(can::encode_command(static_cast<std::uint8_t>(board), page, command));
    }
  }
  return frames;
}

}  // namespace jointd::socketcan
