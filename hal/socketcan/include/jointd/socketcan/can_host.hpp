// The daemon side of the board protocol over any Transport: each tick encodes the commands
// (clamped to the joint limits right before encoding), sends one command frame per board page,
// waits for the status replies until a deadline, decodes them into the joint state
// (joint_tracker.hpp) and each board's health, and feeds the safety state machine
// (host_safety.hpp), carrying out what it decides. The `socketcan` and `can_sim` backends are thin
// shells around it.
//
// Safety. The host starts disarmed and arms only on request_arm(). Any fault — a board reporting a
// latched fault, a board missing `stale_limit_ticks` deadlines in a row, a board of another
// protocol version or kind, a board that disarmed itself, bus-off, the interface down — puts every
// board in the safe state: the next command frames go out disarmed (DC drives off, servos holding).
// Once every cause is gone (the bus is back when the kernel says so or when the boards answer)
// the host asks the boards to clear their latches, waits for `resync_ticks` clean exchanges,
// re-synchronises the positions (velocity estimates restart from fresh samples) and re-arms — at
// most `max_rearms` times in `rearm_window_s`; the fault after that latches every board disarmed
// until an operator arms.
//
// A status counts only as the reply to a command page sent in this exchange, once: an early,
// late or repeated one is discarded and counted. A joint whose reading is refused (no reading,
// out of range, an implausible step: joint_tracker.hpp) reads invalid and gets no drive (the
// command sentinel) while its board's other joints run on.
//
// Foot sensor boards (HostSettings::feet) answer each exchange's commands with their cells'
// forces; a foot whose frame of this exchange is not in by the deadline, or that reports a fault,
// reads invalid for that tick (counted), and nothing else happens: the feet are no joint's.
//
// Non-RT: construction, arm, disarm. [RT]: read, write, drain_events (any one other thread).
#pragma once

#include <jointd/can/codec.hpp>
#include <jointd/hal/backend.hpp>
#include <jointd/hal/joint_map.hpp>
#include <jointd/rt/seqlock.hpp>
#include <jointd/rt/spsc_ring.hpp>
#include <jointd/settings/fields.hpp>
#include <jointd/socketcan/host_events.hpp>
#include <jointd/socketcan/host_safety.hpp>
#include <jointd/socketcan/host_settings.hpp>
#include <jointd/socketcan/joint_tracker.hpp>
#include <jointd/socketcan/transport.hpp>

#include <array>
#include <cstdint>
#include <memory>
#include <string>
#include <tuple>
#include <vector>

namespace jointd::socketcan {

struct HostCounters {
  std::uint64_t exchanges = 0;
  std::uint64_t sends_dropped = 0;
  std::uint64_t late_replies = 0;
  std::uint64_t corrupt_frames = 0;
  std::uint64_t unknown_frames = 0;
  std::uint64_t error_frames = 0;
  std::uint64_t receive_overflows = 0;
  std::uint64_t duplicate_replies = 0;
  std::uint64_t missing_readings = 0;
  std::uint64_t out_of_range_readings = 0;
  std::uint64_t implausible_steps = 0;
  std::uint64_t safe_entries = 0;
  std::uint64_t recoveries = 0;
  std::uint64_t latches = 0;
  std::uint64_t arming_faults = 0;
  std::uint64_t foot_frames_missed = 0;
  std::uint64_t foot_faults = 0;

  static constexpr auto fields() {
    using C = HostCounters;
    return std::tuple{
        settings::counter("exchanges", &C::exchanges, "command exchanges with the boards"),
        settings::counter("sends_dropped", &C::sends_dropped,
                          "command frames dropped with the send queue full (ENOBUFS, EAGAIN)"),
        settings::counter("late_replies", &C::late_replies,
                          "statuses answering no command of this exchange (another sequence, or "
                          "before the page's command was sent), discarded"),
        settings::counter("corrupt_frames", &C::corrupt_frames, "frames the codec refused"),
        settings::counter("unknown_frames", &C::unknown_frames,
                          "frames of another identifier or a board this robot does not have"),
        settings::counter("error_frames", &C::error_frames, "CAN error frames received"),
        settings::counter("receive_overflows", &C::receive_overflows,
                          "frames the kernel dropped from a full receive queue (SO_RXQ_OVFL)"),
        settings::counter("duplicate_replies", &C::duplicate_replies,
                          "second statuses for one page in one exchange, discarded"),
        settings::counter("missing_readings", &C::missing_readings,
                          "positions refused as no reading (the sentinel): that joint invalid"),
        settings::counter("out_of_range_readings", &C::out_of_range_readings,
                          "positions refused beyond the joint's range and "
                          "position_tolerance_rad: that joint invalid"),
        settings::counter("implausible_steps", &C::implausible_steps,
                          "positions refused as further from the last than "
                          "max_joint_speed_rad_s allows: that joint invalid"),
        settings::counter("safe_entries", &C::safe_entries,
                          "times every joint went to the safe state for a fault"),
        settings::counter("recoveries", &C::recoveries,
                          "recoveries from the safe state, re-armed automatically"),
        settings::counter("latches", &C::latches,
                          "faults with max_rearms re-arms already in the window: disarmed until "
                          "an operator arms"),
        settings::counter("arming_faults", &C::arming_faults,
                          "faults while arming (the arming starts its clean exchanges again)"),
        settings::counter("foot_frames_missed", &C::foot_frames_missed,
                          "exchanges in which a foot sensor board's frame was not in by the "
                          "deadline: that foot invalid for the tick"),
        settings::counter("foot_faults", &C::foot_faults,
                          "foot forces frames with FAULT set or a cell without a reading: that "
                          "foot invalid for the tick"),
    };
  }
};

static_assert(settings::field_count<HostCounters>() * sizeof(std::uint64_t) == sizeof(HostCounters),
              "every counter declared in fields()");

class CanHost {
 public:
  CanHost(const hal::HalConfig& hal, const HostSettings& settings, Transport& transport);

  // [RT] Arming, carried out over the next write()s: synchronises with every board (disarmed
  // exchanges until each has answered with the right protocol and kind and no fault,
  // resync_ticks in a row), then arms; gives up after arm_timeout_s of exchanges (arm_attempts).
  // A disarm goes out with the next exchange.
  void request_arm() noexcept;
  void request_disarm() noexcept;
  hal::Drives drives() const noexcept;
  // The boards that stand in the way of arming, and why (hal::Backend::arming_refusal).
  std::string why_arming_failed() const;

  void read(hal::StateFrame& out) const noexcept;
  void write(const hal::CommandFrame& commands) noexcept;

  HostMode mode() const noexcept { return safety_.mode(); }
  HostCounters counters() const noexcept { return counters_; }
  // hal::Backend::read_counters, from any thread: HostCounters by their fields() keys, as of the
  // last finished exchange.
  std::size_t read_counters(std::span<hal::CounterReading> out) const noexcept;
  std::span<const hal::JointInfo> joints() const noexcept { return joints_; }
  // The declared foot sensor boards' feet (HostSettings::feet), in their order.
  std::span<const hal::FootInfo> feet() const noexcept { return foot_info_; }
  // Standard identifiers the boards and the foot sensor boards send: for the CAN socket's
  // exact-ID filter.
  static std::vector<canid_t> receive_ids(std::size_t boards, std::span<const FootBoard> feet = {});

  template <class Consume>
  std::size_t drain_events(Consume&& consume) {
    return events_->drain(consume);
  }

 private:
  struct Board {
    can::BoardKind kind = can::BoardKind::kDcMotor;
    std::uint8_t pages = 1;
    std::array<int, can::kMaxPages * can::kChannelsPerPage> joint{};  // per channel, -1 = none
    std::uint8_t sent_pages = 0;   // bit per page whose command went out in this exchange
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

  struct Foot {
    std::uint8_t board = 0;
    bool fresh = false;              // its frame of this exchange is in
    bool usable = false;             // that frame had no FAULT and a reading for every cell
    bool valid = false;              // as of the last closed exchange
    bool heard = false;              // any frame of it since this exchange began, late ones too
    std::uint32_t silent_ticks = 0;  // exchanges in a row it was not heard
    std::array<double, hal::kMaxFootCells> force{};
  };

  void send_commands(std::span<const double> commands) noexcept;
  void on_foot_forces(const can::Address& at, const can::FootForces& forces) noexcept;
  void await_replies(const timespec& deadline) noexcept;
  void drain() noexcept;
  void handle(const can_frame& frame) noexcept;
  void on_status(const can::Address& at, const can::Status& status) noexcept;
  void on_diagnostics(const can::Address& at, const can::Diagnostics& diagnostics) noexcept;
  void on_heartbeat(const can::Address& at, const can::Heartbeat& heartbeat) noexcept;
  void on_error(const can::ErrorReport& report) noexcept;
  void close_exchange() noexcept;
  // Feeds the state machine and carries out its actions.
  void step(SafetyEvent event, const BoardFindings& findings = {}) noexcept;
  void log_faults() noexcept;  // on the way into the safe state; an arming reports its own failures (why_arming_failed)
  BoardFindings findings() const noexcept;
  std::uint32_t board_faults(const Board& board) const noexcept;  // what the host found
  std::uint32_t bus_faults() const noexcept;                      // bus-off, interface down
  std::uint32_t host_faults(const Board& board) const noexcept;   // the board's and the bus's
  std::uint64_t arm_attempts() const noexcept;                    // exchanges arming may take
  void schedule_diagnostics() noexcept;
  void emit(HostEvent::Kind kind, int board, std::uint32_t bits) noexcept;
  void take_reading(std::size_t joint, std::uint8_t board, std::uint8_t channel,
                    double position) noexcept;
  std::int16_t encode(std::size_t joint, double command) const noexcept;

  std::vector<hal::JointInfo> joints_;
  HostSettings settings_;
  double period_;
  std::array<double, 2> reply_deadline_s_{};  // without, with a diagnostics reply
  Transport& transport_;
  std::vector<Board> boards_;
  std::vector<hal::FootInfo> foot_info_;
  std::vector<Foot> feet_;
  JointTracker tracker_;
  HostSafety safety_;

  std::uint8_t sequence_ = 0;
  bool send_arm_ = false;  // what this exchange's commands carry, as the machine decided
  bool send_clear_ = false;
  bool sent_arm_ = false;  // the commands last sent were armed
  std::uint64_t exchange_count_ = 0;
  std::uint64_t arm_attempts_left_ = 0;  // exchanges a request_arm() may still take
  double sample_time_ = 0;
  timespec epoch_{};

  std::size_t diagnostics_cursor_ = 0;  // round robin over (board, page)
  int diagnostics_board_ = -1;          // this exchange's diagnostics request
  std::uint8_t diagnostics_page_ = 0;

  HostCounters counters_;  // the RT thread's own; other threads read published_counters_
  rt::Seqlock<HostCounters> published_counters_;
  std::unique_ptr<rt::SpscRing<HostEvent, 256>> events_;
};

}  // namespace jointd::socketcan
