// The daemon side of the board protocol over any Transport: each tick encodes the commands
// (clamped to the joint limits right before encoding), sends one command frame per board page,
// waits for the status replies until a deadline, and keeps the joint state, each board's health
// and the robot's safety state. The `socketcan` and `can_sim` backends are thin shells around it.
//
// Safety. The host starts disarmed and arms only through arm(). Any fault — a board reporting a
// latched fault, a board missing `stale_limit_ticks` deadlines in a row, a board of another
// protocol version or kind, a board that disarmed itself, bus-off, the interface down — puts every
// board in the safe state: the next command frames go out disarmed (DC drives off, servos holding).
// Once every cause is gone the host asks the boards to clear their latches, waits for
// `resync_ticks` clean exchanges, re-synchronises the positions (velocity estimates restart from
// fresh samples) and re-arms (with auto_rearm; otherwise it stays disarmed until arm()).
//
// Non-RT: construction, arm, disarm. [RT]: read, write, drain_events (any one other thread).
#pragma once

#include <jointd/can/codec.hpp>
#include <jointd/hal/backend.hpp>
#include <jointd/hal/joint_map.hpp>
#include <jointd/rt/spsc_ring.hpp>
#include <jointd/socketcan/transport.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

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

struct HostSettings {
  std::string interface;                // socketcan only
  double reply_timeout_s = 0.0015;      // after the command frames are sent
  std::uint32_t stale_limit_ticks = 1;  // a missed deadline is a lost board: all go safe
  double velocity_filter = 0.5;  // v += k (dq/dt - v) per fresh sample, like the board firmware
  std::uint32_t diagnostics_every_ticks = 4;
  std::uint32_t resync_ticks = 3;
  bool auto_rearm = true;
  double arm_timeout_s = 0.5;
};

// Reads `hal.socketcan` (every key optional; `interface` only when `with_interface`).
HostSettings parse_host_settings(const settings::ConfigSource& source, bool with_interface);

enum class HostMode : std::uint8_t { kDisarmed, kArmed, kSafe, kRecovering };

struct HostCounters {
  std::uint64_t exchanges = 0;
  std::uint64_t sends_dropped = 0;   // ENOBUFS / EAGAIN
  std::uint64_t late_replies = 0;    // a status with another exchange's sequence
  std::uint64_t corrupt_frames = 0;  // refused by the codec
  std::uint64_t unknown_frames = 0;  // another identifier, or a board this robot does not have
  std::uint64_t error_frames = 0;
  std::uint64_t receive_overflows = 0;  // SO_RXQ_OVFL
  std::uint64_t safe_entries = 0;
  std::uint64_t recoveries = 0;
};

// What the log should say, produced on the RT path and drained by another thread.
struct HostEvent {
  enum class Kind : std::uint8_t {
    kSafeState,    // every joint to the safe state; `bits` of `board` say why (-1: the bus)
    kBoardFaults,  // a board's latched fault bits became known (diagnostics)
    kRecovered,    // positions re-synchronised; re-armed when `bits` is 1
    kBusWarning,   // error passive / warning / controller overflow (`bits`: 1 passive)
    kBackToActive,
  };
  std::uint64_t exchange = 0;
  Kind kind = Kind::kSafeState;
  int board = -1;
  std::uint32_t bits = 0;
};
std::string describe(const HostEvent& event);
std::string describe_fault_bits(std::uint32_t bits);

class CanHost {
 public:
  CanHost(const hal::HalConfig& hal, const HostSettings& settings, Transport& transport);

  // Synchronises with every board (disarmed exchanges until each has answered with the right
  // protocol and kind and no fault, resync_ticks in a row), then arms. Paces itself to the period
  // unless `lockstep`. False with the boards that failed, and why.
  bool arm(std::string& why_not, bool lockstep);
  // Disarms and tells the boards at once (one exchange).
  void disarm() noexcept;

  void read(hal::StateFrame& out) const noexcept;
  void write(const hal::CommandFrame& commands) noexcept;

  HostMode mode() const noexcept { return mode_; }
  HostCounters counters() const noexcept { return counters_; }
  // Standard identifiers the boards send: for the CAN socket's exact-ID filter.
  static std::vector<canid_t> receive_ids(std::size_t boards);

  template <class Consume>
  std::size_t drain_events(Consume&& consume) {
    return events_->drain(consume);
  }

 private:
  struct Board {
    can::BoardKind kind = can::BoardKind::kDcMotor;
    std::uint8_t pages = 1;
    std::array<int, can::kMaxPages * can::kChannelsPerPage> joint{};  // per channel, -1 = none
    std::uint8_t fresh_pages = 0;  // bit per page answered in this exchange
    bool heartbeat_seen = false;
    bool protocol_ok = false;
    bool reports_fault = false;  // the FAULT bit of its latest status
    bool reports_armed = false;
    bool unexpected_disarm = false;
    std::uint8_t fault_bits = 0;  // latched, as its diagnostics or heartbeat said
    bool fault_bits_known = false;
    std::uint64_t stale_ticks = 0;
    std::uint64_t frames_lost = 0;
  };
  struct Joint {
    double position = 0;
    double velocity = 0;
    double current = 0;
    bool sampled = false;           // has a position at all
    std::uint64_t last_sample = 0;  // exchange of the latest position
    bool resync = true;             // the next sample restarts the velocity estimate
  };

  void exchange(std::span<const double> commands, bool arm, bool clear_fault) noexcept;
  void send_commands(std::span<const double> commands, bool arm, bool clear_fault) noexcept;
  void await_replies(const timespec& deadline) noexcept;
  void drain() noexcept;
  void handle(const can_frame& frame) noexcept;
  void on_status(const can::Address& at, const can::Status& status) noexcept;
  void on_diagnostics(const can::Address& at, const can::Diagnostics& diagnostics) noexcept;
  void on_heartbeat(const can::Address& at, const can::Heartbeat& heartbeat) noexcept;
  void on_error(const can::ErrorReport& report) noexcept;
  bool check_faults() noexcept;  // any board with a host fault; logs them on the way to safe
  void close_exchange() noexcept;
  std::uint32_t host_faults(const Board& board) const noexcept;
  bool board_clean(const Board& board) const noexcept;
  void enter_safe() noexcept;
  void finish_recovery(bool rearm) noexcept;
  void schedule_diagnostics() noexcept;
  void emit(HostEvent::Kind kind, int board, std::uint32_t bits) noexcept;
  std::int16_t encode(std::size_t joint, double command) const noexcept;

  std::vector<hal::JointInfo> joints_;
  HostSettings settings_;
  double period_;
  Transport& transport_;
  std::vector<Board> boards_;
  std::vector<Joint> joint_state_;

  HostMode mode_ = HostMode::kDisarmed;
  bool arming_ = false;  // a recovery started by arm(): it ends armed whatever auto_rearm says
  std::uint32_t clean_exchanges_ = 0;
  std::uint8_t sequence_ = 0;
  bool sent_arm_ = false;  // the current exchange's commands were armed
  std::uint64_t exchange_count_ = 0;
  double sample_time_ = 0;
  timespec epoch_{};

  bool bus_off_ = false;
  bool network_down_ = false;
  bool error_passive_ = false;

  std::size_t diagnostics_cursor_ = 0;  // round robin over (board, page)
  int diagnostics_board_ = -1;          // this exchange's diagnostics request
  std::uint8_t diagnostics_page_ = 0;

  HostCounters counters_;
  std::unique_ptr<rt::SpscRing<HostEvent, 256>> events_;
};

}  // namespace jointd::socketcan
