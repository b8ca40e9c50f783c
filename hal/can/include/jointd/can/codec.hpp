// The pure codec of the board protocol: frame builders and parsers, scalings, error-frame reading
// and the worst-case bus load. No I/O, no allocation, no exceptions: every function is [RT].
//
// Parsers are strict. A frame is accepted only with the identifier, flags and length of its
// message, a page the board has and every reserved bit clear; anything else is refused as corrupt,
// so a bit flip the CAN CRC missed (or a misbehaving node) cannot become a motor command.
#pragma once

#include <linux/can.h>
#include <jointd/can/protocol.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>

namespace jointd::can {

enum class MessageKind : std::uint8_t {
  kCommand,
  kStatus,
  kDiagnostics,
  kHeartbeat,
  kFootForces,
  kError,    // a controller error frame (CAN_ERR_FLAG)
  kUnknown,  // any other identifier, an extended or remote frame
};

struct Address {
  MessageKind kind = MessageKind::kUnknown;
  std::uint8_t board = 0;
  std::uint8_t page = 0;
};

// The identifier of a message; `page` is 0 for heartbeats and foot forces. A foot force frame's
// `board` is the foot sensor board's own number (0-15), not a motor board's.
canid_t message_id(MessageKind kind, std::uint8_t board, std::uint8_t page) noexcept;
// What a frame's identifier and flags say it is (its payload is not looked at).
Address classify(const can_frame& frame) noexcept;

// Host -> board, every tick: three commands of one page, the rolling sequence and flags.
struct Command {
  std::array<std::int16_t, kChannelsPerPage> raw{};  // scaled commands or kCommandSentinel
  std::uint8_t sequence = 0;
  std::uint8_t flags = 0;  // kCommandArm | kCommandDiagnosticsRequest | kCommandClearFault
  std::uint8_t version = kProtocolVersion;
};

// Board -> host, in reply to every command page: three positions, the echoed sequence.
struct Status {
  std::array<std::int32_t, kChannelsPerPage> raw_position{};  // 18-bit counts or the sentinel
  std::uint8_t sequence = 0;                                  // of the command this answers
  bool armed = false;
  bool fault = false;  // a fault is latched; its bits come with the diagnostics
};

// Board -> host, when a command asks for it: currents of one page, latched faults, supply.
struct Diagnostics {
  std::array<std::int16_t, kChannelsPerPage> raw_current{};  // mA counts or the sentinel
  std::uint8_t fault_bits = 0;
  std::uint8_t raw_supply = kSupplySentinel;
};

// Board -> host, every 100 ms and at boot.
struct Heartbeat {
  std::uint8_t version = kProtocolVersion;
  BoardKind kind = BoardKind::kDcMotor;
  BoardState state = BoardState::kBoot;
  std::uint8_t fault_bits = 0;
};

// Foot sensor board -> host, once per exchange, on the exchange's first command frame: the
// normal force of each of a foot's load cells and the sequence of that command.
struct FootForces {
  std::array<std::uint16_t, kFootCellsPerFrame> raw{};  // 0.2 N counts or kFootForceSentinel
  std::uint8_t sequence = 0;  // of the exchange's commands, as they carried it
  bool fault = false;         // the sensor board's own fault: its forces are not to be used
};

// What a controller error frame reports (only what the host asks the kernel for: bus errors and
// missing ACKs are left out, they flood).
struct ErrorReport {
  bool bus_off = false;
  bool restarted = false;            // the controller left bus-off
  bool error_passive = false;        // tx or rx error counter beyond 127
  bool error_warning = false;        // beyond 96
  bool back_to_active = false;       // counters fell back below 96
  bool controller_overflow = false;  // the controller's rx or tx buffer overflowed
  bool tx_timeout = false;
  bool transceiver = false;
};

can_frame encode_command(std::uint8_t board, std::uint8_t page, const Command& command) noexcept;
can_frame encode_status(std::uint8_t board, std::uint8_t page, const Status& status) noexcept;
can_frame encode_diagnostics(std::uint8_t board, std::uint8_t page,
                             const Diagnostics& diagnostics) noexcept;
can_frame encode_heartbeat(std::uint8_t board, const Heartbeat& heartbeat) noexcept;
can_frame encode_foot_forces(std::uint8_t board, const FootForces& forces) noexcept;

// Each parser returns false for a frame that is not a well-formed message of its kind; `at` gets
// the board and page. A command of another protocol version parses (so the board can report it)
// with its version field set; a heartbeat with an unknown board kind or state is refused.
bool decode_command(const can_frame& frame, Address& at, Command& out) noexcept;
bool decode_status(const can_frame& frame, Address& at, Status& out) noexcept;
bool decode_diagnostics(const can_frame& frame, Address& at, Diagnostics& out) noexcept;
bool decode_heartbeat(const can_frame& frame, Address& at, Heartbeat& out) noexcept;
bool decode_foot_forces(const can_frame& frame, Address& at, FootForces& out) noexcept;
bool decode_error(const can_frame& frame, ErrorReport& out) noexcept;

// Scalings, rounding to the nearest count and saturating at the largest one. NaN encodes as the
// sentinel; decoding the sentinel gives NaN.
std::int16_t encode_volts(double volts) noexcept;
double decode_volts(std::int16_t raw) noexcept;
std::int16_t encode_servo_target(double radians) noexcept;
double decode_servo_target(std::int16_t raw) noexcept;
std::int32_t encode_position(double radians) noexcept;
double decode_position(std::int32_t raw) noexcept;
std::int16_t encode_current(double amps) noexcept;
double decode_current(std::int16_t raw) noexcept;
std::uint8_t encode_supply(double volts) noexcept;
double decode_supply(std::uint8_t raw) noexcept;
// A force below 0 encodes as 0 (a load cell reads compression only), above 1638 N as the largest.
std::uint16_t encode_foot_force(double newtons) noexcept;
double decode_foot_force(std::uint16_t raw) noexcept;

// Bus load. A classic frame with an 11-bit identifier and n data bytes takes at most
// 47 + 8n + floor((34 + 8n - 1) / 4) bits: 34 + 8n bits are subject to stuffing, each run of
// four more can force a stuff bit (Davis et al., "CAN schedulability analysis: refuted,
// revisited and revised", 2007).
constexpr unsigned worst_case_frame_bits(unsigned data_bytes) noexcept {
  return 47 + 8 * data_bytes + (34 + 8 * data_bytes - 1) / 4;
}

struct FrameRate {
  unsigned data_bytes = 0;
  double per_second = 0;
};

// Fraction of the bit rate the traffic takes at worst.
double worst_case_load(std::span<const FrameRate> traffic, double bit_rate = kBitRate) noexcept;

// The protocol's own traffic: per tick one command and one status frame per page of every board,
// one diagnostics reply every `diagnostics_every_ticks`, and each board's heartbeat.
struct Schedule {
  std::span<const BoardKind> boards;
  double tick_rate_hz = 250;
  unsigned diagnostics_every_ticks = 4;
  double heartbeat_period_s = kHeartbeatPeriodS;
};
std::array<FrameRate, 4> traffic_of(const Schedule& schedule) noexcept;

}  // namespace jointd::can
