// What the host found and what the log says about it: the host's fault bits in BoardHealth, and
// the events CanHost produces on the RT path for another thread to describe and write.
#pragma once

#include <jointd/hal/backend.hpp>

#include <cstdint>
#include <span>
#include <string>

namespace jointd::socketcan {

// BoardHealth::fault_bits: the board's own latched faults (can::kFault*) in the low byte, what
// the host found above it.
inline constexpr std::uint32_t kHostLost = 1u << 8;        // missed stale_limit deadlines
inline constexpr std::uint32_t kHostBoardFault = 1u << 9;  // the board reports a fault latched
inline constexpr std::uint32_t kHostProtocolMismatch = 1u << 10;  // other version or board kind
inline constexpr std::uint32_t kHostUnexpectedDisarm = 1u << 11;  // armed commands, disarmed reply
inline constexpr std::uint32_t kHostBusOff = 1u << 12;            // on every board
inline constexpr std::uint32_t kHostNetworkDown = 1u << 13;       // on every board
inline constexpr std::uint32_t kHostHeldSafe = 1u << 14;      // safe because of a fault elsewhere
inline constexpr std::uint32_t kHostErrorPassive = 1u << 15;  // warning only: the bus is noisy

// What the log should say, produced on the RT path and drained by another thread.
struct HostEvent {
  enum class Kind : std::uint8_t {
    kSafeState,    // every joint to the safe state; `bits` of `board` say why (-1: the bus)
    kBoardFaults,  // a board's latched fault bits became known (diagnostics)
    kRecovered,    // positions re-synchronised, re-armed (`bits`: re-arms in the window so far)
    kLatched,      // a fault with the re-arm budget spent: disarmed until an operator arms
    kBusWarning,   // error passive / warning / controller overflow (`bits`: 1 passive)
    kBackToActive,
    kArmGivenUp,    // a request_arm() ran out of time: the boards did not stay clean
    kJointInvalid,  // `joint` (on `board`, `channel`) read `value`: refused, ReadingFault `bits`
    kJointValid,    // `joint` reads plausibly again
  };
  std::uint64_t exchange = 0;
  Kind kind = Kind::kSafeState;
  int board = -1;
  std::uint32_t bits = 0;
  int joint = -1;
  std::uint8_t channel = 0;
  double value = 0;  // rad, the refused reading (NaN: none)
};
// In words; `joints` names the joints of kJointInvalid and kJointValid.
std::string describe(const HostEvent& event, std::span<const hal::JointInfo> joints = {});
std::string describe_fault_bits(std::uint32_t bits);

}  // namespace jointd::socketcan
