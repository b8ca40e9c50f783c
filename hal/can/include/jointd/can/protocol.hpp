// The GuRoo motor-board protocol, message map version 1 (docs/can-protocol.md): classic CAN 2.0A at
// 1 Mbit/s, 11-bit identifiers, little-endian payloads, fixed integer scalings. Every identifier is
// a function base + 0x10 * page + board, so one board's frames differ only in the low nibble.
//
// Both sides use these constants: the daemon's socketcan backend and the board firmware (here the
// simulated boards of hal/can_board_sim).
#pragma once

#include <cstddef>
#include <cstdint>

namespace jointd::can {

inline constexpr std::uint8_t kProtocolVersion = 1;
inline constexpr std::uint32_t kBitRate = 1'000'000;  // bit/s
inline constexpr std::size_t kMaxBoards = 16;         // the low nibble of an identifier
inline constexpr std::size_t kChannelsPerPage = 3;    // motor commands or positions per frame
inline constexpr std::size_t kMaxPages = 2;           // a servo board's six channels

// Identifier bases, in priority order (a lower identifier wins arbitration): commands first, so a
// disarm reaches the boards ahead of everything else on a loaded bus.
inline constexpr std::uint16_t kCommandBase = 0x100;      // host -> board, every tick
inline constexpr std::uint16_t kStatusBase = 0x180;       // board -> host, reply to a command
inline constexpr std::uint16_t kDiagnosticsBase = 0x280;  // board -> host, when requested
inline constexpr std::uint16_t kFootForcesBase = 0x300;   // foot sensor board -> host, each tick
inline constexpr std::uint16_t kHeartbeatBase = 0x700;    // board -> host, every 100 ms
inline constexpr std::uint16_t kPageStride = 0x10;

inline constexpr std::uint8_t kCommandLength = 8;
inline constexpr std::uint8_t kStatusLength = 8;
inline constexpr std::uint8_t kDiagnosticsLength = 8;
inline constexpr std::uint8_t kHeartbeatLength = 4;
inline constexpr std::uint8_t kFootForcesLength = 8;

// What a board drives; announced in its heartbeat. It fixes the channel count and what a command
// means: volts for DC motors, a position target for servos.
enum class BoardKind : std::uint8_t { kDcMotor = 0, kServo = 1 };

constexpr std::size_t channel_count(BoardKind kind) noexcept {
  return kind == BoardKind::kDcMotor ? 3 : 6;
}
constexpr std::size_t page_count(BoardKind kind) noexcept {
  return channel_count(kind) / kChannelsPerPage;
}

// Scalings. Raw command values span [-32767, 32767]; -32768 is the sentinel.
inline constexpr double kVoltsPerCount = 0.002;           // DC command: ±65.534 V
inline constexpr double kServoRadiansPerCount = 1e-4;     // servo target: ±3.2767 rad
inline constexpr double kPositionRadiansPerCount = 2e-5;  // status positions, 18 bits: ±2.62 rad
inline constexpr double kAmpsPerCount = 0.001;            // diagnostics currents: ±32.767 A
inline constexpr double kSupplyVoltsPerCount = 0.25;      // diagnostics supply: 0..63.5 V
inline constexpr int kPositionBits = 18;
inline constexpr double kNewtonsPerCount = 0.2;  // foot cell forces, 13 bits: 0..1638 N
inline constexpr int kFootForceBits = 13;
inline constexpr std::size_t kFootCellsPerFrame = 4;

inline constexpr std::int16_t kCommandSentinel = -32768;  // DC: drive off; servo: hold position
inline constexpr std::int16_t kCommandMax = 32767;
inline constexpr std::int32_t kPositionSentinel = -(1 << (kPositionBits - 1));  // no reading
inline constexpr std::int32_t kPositionMax = (1 << (kPositionBits - 1)) - 1;
inline constexpr std::int16_t kCurrentSentinel = -32768;                         // no reading
inline constexpr std::uint8_t kSupplySentinel = 0xFF;                            // no reading
inline constexpr std::uint16_t kFootForceSentinel = (1u << kFootForceBits) - 1;  // no reading
inline constexpr std::uint16_t kFootForceMax = kFootForceSentinel - 1;           // 1638.0 N

// Command frame, byte 7: flags in the low nibble, the sender's protocol version in the high one.
inline constexpr std::uint8_t kCommandArm = 1u << 0;                 // drive the outputs
inline constexpr std::uint8_t kCommandDiagnosticsRequest = 1u << 1;  // reply with diagnostics too
inline constexpr std::uint8_t kCommandClearFault = 1u << 2;          // unlatch a cleared fault
inline constexpr std::uint8_t kCommandFlagMask = 0x07;

// A board's latched faults (diagnostics byte 6, heartbeat byte 3). A latched board is in the safe
// state: DC drives off, servos holding where they were; only a command with kCommandClearFault
// unlatches it, and only once the cause is gone.
inline constexpr std::uint8_t kFaultWatchdog = 1u << 0;        // commands stopped for too long
inline constexpr std::uint8_t kFaultSequenceFrozen = 1u << 1;  // the command sequence stopped
inline constexpr std::uint8_t kFaultOverCurrent = 1u << 2;
inline constexpr std::uint8_t kFaultOverTemperature = 1u << 3;
inline constexpr std::uint8_t kFaultUnderVoltage = 1u << 4;
inline constexpr std::uint8_t kFaultEncoder = 1u << 5;
inline constexpr std::uint8_t kFaultProtocol = 1u << 6;  // a command of another protocol version
inline constexpr std::uint8_t kFaultInternal = 1u << 7;

// Heartbeat byte 2.
enum class BoardState : std::uint8_t { kBoot = 0, kDisarmed = 1, kArmed = 2, kFaulted = 3 };

// The board's heartbeat period, and the default of its command watchdog.
inline constexpr double kHeartbeatPeriodS = 0.1;

}  // namespace jointd::can
