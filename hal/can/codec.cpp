#include <linux/can/error.h>
#include <jointd/can/codec.hpp>

#include <algorithm>
#include <cmath>

namespace jointd::can {

namespace {

can_frame make_frame(canid_t id, std::uint8_t length) noexcept {
  can_frame frame{};
  frame.can_id = id;
  frame.len = length;
  return frame;
}

void put_u16(std::uint8_t* at, std::uint16_t value) noexcept {
  at[0] = static_cast<std::uint8_t>(value & 0xFF);
  at[1] = static_cast<std::uint8_t>(value >> 8);
}

std::uint16_t get_u16(const std::uint8_t* at) noexcept {
  return static_cast<std::uint16_t>(at[0] | (at[1] << 8));
}

std::uint64_t get_u64(const std::uint8_t* at) noexcept {
  std::uint64_t value = 0;
  for (int i = 7; i >= 0; --i) value = (value << 8) | at[i];
  return value;
}

void put_u64(std::uint8_t* at, std::uint64_t value) noexcept {
  for (int i = 0; i < 8; ++i) at[i] = static_cast<std::uint8_t>(value >> (8 * i));
}

std::int16_t as_signed16(std::uint16_t bits) noexcept {
  return static_cast<std::int16_t>(bits);  // two's complement (C++20)
}

// Sign-extends the low kPositionBits of `bits`.
std::int32_t as_position(std::uint64_t bits) noexcept {
  constexpr std::uint32_t mask = (1u << kPositionBits) - 1;
  constexpr std::uint32_t sign = 1u << (kPositionBits - 1);
  const std::uint32_t value = static_cast<std::uint32_t>(bits) & mask;
  return static_cast<std::int32_t>(value ^ sign) - static_cast<std::int32_t>(sign);
}

// A frame of `kind` at `base`: standard identifier, no flags, a board and page in range.
bool addressed(const can_frame& frame, std::uint16_t base, std::size_t pages, std::uint8_t length,
               Address& at) noexcept {
  // No flag and nothing beyond the 11 identifier bits: a standard data frame only.
  if ((frame.can_id & ~CAN_SFF_MASK) != 0 || frame.len != length) return false;
  const canid_t id = frame.can_id;
  if (id < base || id >= base + pages * kPageStride) return false;
  at.board = static_cast<std::uint8_t>(id & 0x0F);
  at.page = static_cast<std::uint8_t>((id - base) / kPageStride);
  return true;
}

std::int16_t scale16(double value, double per_count) noexcept {
  if (std::isnan(value)) return kCommandSentinel;
  const double counts =
      std::clamp(std::round(value / per_count), -double{kCommandMax}, double{kCommandMax});
  return static_cast<std::int16_t>(counts);
}

double unscale16(std::int16_t raw, double per_count) noexcept {
  return raw == kCommandSentinel ? std::nan("") : raw * per_count;
}

}  // namespace

canid_t message_id(MessageKind kind, std::uint8_t board, std::uint8_t page) noexcept {
  const canid_t offset = static_cast<canid_t>(page) * kPageStride + (board & 0x0F);
  switch (kind) {
    case MessageKind::kCommand:
      return kCommandBase + offset;
    case MessageKind::kStatus:
      return kStatusBase + offset;
    case MessageKind::kDiagnostics:
      return kDiagnosticsBase + offset;
    case MessageKind::kHeartbeat:
      return kHeartbeatBase + (board & 0x0F);
    case MessageKind::kFootForces:
      return kFootForcesBase + (board & 0x0F);
    case MessageKind::kError:
    case MessageKind::kUnknown:
      break;
  }
  return CAN_SFF_MASK;
}

Address classify(const can_frame& frame) noexcept {
  Address at;
  if (frame.can_id & CAN_ERR_FLAG) {
    at.kind = MessageKind::kError;
    return at;
  }
  if (frame.can_id & ~CAN_SFF_MASK) return at;  // extended, remote or malformed
  const canid_t id = frame.can_id;
  at.board = static_cast<std::uint8_t>(id & 0x0F);
  const auto paged = [&](std::uint16_t base, MessageKind kind) {
    if (id < base || id >= base + kMaxPages * kPageStride) return false;
    at.kind = kind;
    at.page = static_cast<std::uint8_t>((id - base) / kPageStride);
    return true;
  };
  if (paged(kCommandBase, MessageKind::kCommand) || paged(kStatusBase, MessageKind::kStatus) ||
      paged(kDiagnosticsBase, MessageKind::kDiagnostics)) {
    return at;
  }
  if (id >= kHeartbeatBase && id < kHeartbeatBase + kMaxBoards) at.kind = MessageKind::kHeartbeat;
  if (id >= kFootForcesBase && id < kFootForcesBase + kMaxBoards) {
    at.kind = MessageKind::kFootForces;
  }
  return at;
}

can_frame encode_command(std::uint8_t board, std::uint8_t page, const Command& command) noexcept {
  can_frame frame = make_frame(message_id(MessageKind::kCommand, board, page), kCommandLength);
  for (std::size_t c = 0; c < kChannelsPerPage; ++c) {
    put_u16(&frame.data[2 * c], static_cast<std::uint16_t>(command.raw[c]));
  }
  frame.data[6] = command.sequence;
  frame.data[7] = static_cast<std::uint8_t>((command.flags & kCommandFlagMask) |
                                            ((command.version & 0x0F) << 4));
  return frame;
}

bool decode_command(const can_frame& frame, Address& at, Command& out) noexcept {
  if (!addressed(frame, kCommandBase, kMaxPages, kCommandLength, at)) return false;
  if (frame.data[7] & 0x08) return false;  // reserved
  for (std::size_t c = 0; c < kChannelsPerPage; ++c) {
    out.raw[c] = as_signed16(get_u16(&frame.data[2 * c]));
  }
  out.sequence = frame.data[6];
  out.flags = frame.data[7] & kCommandFlagMask;
  out.version = frame.data[7] >> 4;
  at.kind = MessageKind::kCommand;
  return true;
}

// Status payload, one little-endian 64-bit word: positions in bits 0-17, 18-35, 36-53, the echoed
// sequence in 54-61, armed in 62, fault in 63.
can_frame encode_status(std::uint8_t board, std::uint8_t page, const Status& status) noexcept {
  can_frame frame = make_frame(message_id(MessageKind::kStatus, board, page), kStatusLength);
  constexpr std::uint64_t mask = (1u << kPositionBits) - 1;
  std::uint64_t word = 0;
  for (std::size_t c = 0; c < kChannelsPerPage; ++c) {
    const std::int32_t raw = std::clamp(status.raw_position[c], kPositionSentinel, kPositionMax);
    word |= (static_cast<std::uint64_t>(static_cast<std::uint32_t>(raw)) & mask)
            << (kPositionBits * c);
  }
  word |= static_cast<std::uint64_t>(status.sequence) << 54;
  word |= static_cast<std::uint64_t>(status.armed) << 62;
  word |= static_cast<std::uint64_t>(status.fault) << 63;
  put_u64(frame.data, word);
  return frame;
}

bool decode_status(const can_frame& frame, Address& at, Status& out) noexcept {
  if (!addressed(frame, kStatusBase, kMaxPages, kStatusLength, at)) return false;
  const std::uint64_t word = get_u64(frame.data);
  for (std::size_t c = 0; c < kChannelsPerPage; ++c) {
    out.raw_position[c] = as_position(word >> (kPositionBits * c));
  }
  out.sequence = static_cast<std::uint8_t>(word >> 54);
  out.armed = (word >> 62) & 1;
  out.fault = (word >> 63) & 1;
  at.kind = MessageKind::kStatus;
  return true;
}

can_frame encode_diagnostics(std::uint8_t board, std::uint8_t page,
                             const Diagnostics& diagnostics) noexcept {
  can_frame frame =
      make_frame(message_id(MessageKind::kDiagnostics, board, page), kDiagnosticsLength);
  for (std::size_t c = 0; c < kChannelsPerPage; ++c) {
    put_u16(&frame.data[2 * c], static_cast<std::uint16_t>(diagnostics.raw_current[c]));
  }
  frame.data[6] = diagnostics.fault_bits;
  frame.data[7] = diagnostics.raw_supply;
  return frame;
}

bool decode_diagnostics(const can_frame& frame, Address& at, Diagnostics& out) noexcept {
  if (!addressed(frame, kDiagnosticsBase, kMaxPages, kDiagnosticsLength, at)) return false;
  for (std::size_t c = 0; c < kChannelsPerPage; ++c) {
    out.raw_current[c] = as_signed16(get_u16(&frame.data[2 * c]));
  }
  out.fault_bits = frame.data[6];
  out.raw_supply = frame.data[7];
  at.kind = MessageKind::kDiagnostics;
  return true;
}

can_frame encode_heartbeat(std::uint8_t board, const Heartbeat& heartbeat) noexcept {
  can_frame frame = make_frame(message_id(MessageKind::kHeartbeat, board, 0), kHeartbeatLength);
  frame.data[0] = heartbeat.version;
  frame.data[1] = static_cast<std::uint8_t>(heartbeat.kind);
  frame.data[2] = static_cast<std::uint8_t>(heartbeat.state);
  frame.data[3] = heartbeat.fault_bits;
  return frame;
}

bool decode_heartbeat(const can_frame& frame, Address& at, Heartbeat& out) noexcept {
  if (!addressed(frame, kHeartbeatBase, 1, kHeartbeatLength, at)) return false;
  if (frame.data[1] > static_cast<std::uint8_t>(BoardKind::kServo) ||
      frame.data[2] > static_cast<std::uint8_t>(BoardState::kFaulted)) {
    return false;
  }
  out.version = frame.data[0];
  out.kind = static_cast<BoardKind>(frame.data[1]);
  out.state = static_cast<BoardState>(frame.data[2]);
  out.fault_bits = frame.data[3];
  at.kind = MessageKind::kHeartbeat;
  return true;
}

// Foot forces payload, one little-endian 64-bit word: four 13-bit cells in bits 0-12, 13-25, 26-38,
// 39-51, the sequence in 52-59, bits 60-62 reserved (0), fault in 63.
can_frame encode_foot_forces(std::uint8_t board, const FootForces& forces) noexcept {
  can_frame frame = make_frame(message_id(MessageKind::kFootForces, board, 0), kFootForcesLength);
  std::uint64_t word = 0;
  for (std::size_t c = 0; c < kFootCellsPerFrame; ++c) {
    const std::uint16_t raw = std::min(forces.raw[c], kFootForceSentinel);
    word |= static_cast<std::uint64_t>(raw) << (kFootForceBits * c);
  }
  word |= static_cast<std::uint64_t>(forces.sequence) << 52;
  word |= static_cast<std::uint64_t>(forces.fault) << 63;
  put_u64(frame.data, word);
  return frame;
}

bool decode_foot_forces(const can_frame& frame, Address& at, FootForces& out) noexcept {
  if (!addressed(frame, kFootForcesBase, 1, kFootForcesLength, at)) return false;
  const std::uint64_t word = get_u64(frame.data);
  if ((word >> 60) & 0x7) return false;  // reserved
  for (std::size_t c = 0; c < kFootCellsPerFrame; ++c) {
    out.raw[c] = static_cast<std::uint16_t>((word >> (kFootForceBits * c)) & kFootForceSentinel);
  }
  out.sequence = static_cast<std::uint8_t>(word >> 52);
  out.fault = (word >> 63) & 1;
  at.kind = MessageKind::kFootForces;
  return true;
}

bool decode_error(const can_frame& frame, ErrorReport& out) noexcept {
  if (!(frame.can_id & CAN_ERR_FLAG) || frame.len != CAN_ERR_DLC) return false;
  const canid_t classes = frame.can_id & CAN_ERR_MASK;
  const std::uint8_t controller = frame.data[1];
  out = ErrorReport{};
  out.bus_off = classes & CAN_ERR_BUSOFF;
  out.restarted = classes & CAN_ERR_RESTARTED;
  out.tx_timeout = classes & CAN_ERR_TX_TIMEOUT;
  out.transceiver = classes & CAN_ERR_TRX;
  if (classes & CAN_ERR_CRTL) {
    out.error_passive = controller & (CAN_ERR_CRTL_RX_PASSIVE | CAN_ERR_CRTL_TX_PASSIVE);
    out.error_warning = controller & (CAN_ERR_CRTL_RX_WARNING | CAN_ERR_CRTL_TX_WARNING);
    out.back_to_active = controller & CAN_ERR_CRTL_ACTIVE;
    out.controller_overflow = controller & (CAN_ERR_CRTL_RX_OVERFLOW | CAN_ERR_CRTL_TX_OVERFLOW);
  }
  return true;
}

std::int16_t encode_volts(double volts) noexcept {
  return scale16(volts, kVoltsPerCount);
}
double decode_volts(std::int16_t raw) noexcept {
  return unscale16(raw, kVoltsPerCount);
}
std::int16_t encode_servo_target(double radians) noexcept {
  return scale16(radians, kServoRadiansPerCount);
}
double decode_servo_target(std::int16_t raw) noexcept {
  return unscale16(raw, kServoRadiansPerCount);
}
std::int16_t encode_current(double amps) noexcept {
  return scale16(amps, kAmpsPerCount);
}
double decode_current(std::int16_t raw) noexcept {
  return unscale16(raw, kAmpsPerCount);
}

std::int32_t encode_position(double radians) noexcept {
  if (std::isnan(radians)) return kPositionSentinel;
  const double counts = std::clamp(std::round(radians / kPositionRadiansPerCount),
                                   -double{kPositionMax}, double{kPositionMax});
  return static_cast<std::int32_t>(counts);
}

double decode_position(std::int32_t raw) noexcept {
  return raw == kPositionSentinel ? std::nan("") : raw * kPositionRadiansPerCount;
}

std::uint8_t encode_supply(double volts) noexcept {
  if (std::isnan(volts)) return kSupplySentinel;
  return static_cast<std::uint8_t>(
      std::clamp(std::round(volts / kSupplyVoltsPerCount), 0.0, kSupplySentinel - 1.0));
}

double decode_supply(std::uint8_t raw) noexcept {
  return raw == kSupplySentinel ? std::nan("") : raw * kSupplyVoltsPerCount;
}

std::uint16_t encode_foot_force(double newtons) noexcept {
  if (std::isnan(newtons)) return kFootForceSentinel;
  return static_cast<std::uint16_t>(
      std::clamp(std::round(newtons / kNewtonsPerCount), 0.0, double{kFootForceMax}));
}

double decode_foot_force(std::uint16_t raw) noexcept {
  return raw == kFootForceSentinel ? std::nan("") : raw * kNewtonsPerCount;
}

double worst_case_load(std::span<const FrameRate> traffic, double bit_rate) noexcept {
  double bits = 0;
  for (const FrameRate& rate : traffic)
    bits += worst_case_frame_bits(rate.data_bytes) * rate.per_second;
  return bits / bit_rate;
}

std::array<FrameRate, 4> traffic_of(const Schedule& schedule) noexcept {
  double pages = 0;
  for (BoardKind kind : schedule.boards) pages += static_cast<double>(page_count(kind));
  const double tick = schedule.tick_rate_hz;
  return {FrameRate{kCommandLength, pages * tick}, FrameRate{kStatusLength, pages * tick},
          FrameRate{kDiagnosticsLength, tick / std::max(1u, schedule.diagnostics_every_ticks)},
          FrameRate{kHeartbeatLength,
                    static_cast<double>(schedule.boards.size()) / schedule.heartbeat_period_s}};
}

}  // namespace jointd::can
