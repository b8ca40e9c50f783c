// GuRoo's motor boards, simulated: the firmware side of the board protocol (the same codec as the
// daemon's), driving an inner HAL backend (`sim`: the Simbody GuRoo; `mock`) as the boards' plant.
// Each board answers its command pages with status pages (and diagnostics when asked), sends a
// heartbeat every 100 ms, and keeps the firmware's safety rules:
//   - it drives its outputs only while armed by the commands and no fault is latched;
//   - it latches a fault when an armed board gets no command for `watchdog_ticks` periods
//     (kFaultWatchdog), when `freeze_limit` commands in a row carry one sequence number
//     (kFaultSequenceFrozen), or on a command of another protocol version (kFaultProtocol);
//   - in the safe state DC channels get 0 V and servos hold where they were when it began;
//   - a latch clears only on a command with kCommandClearFault, once its cause is gone; that
//     command leaves the board disarmed, the next armed one arms it.
// Foot sensor boards, where given, answer each exchange's first command frame with the plant's
// foot forces. Faults can be injected for tests: silence, late replies, corrupt frames, a frozen
// sequence echo, a latched board fault, a channel's wrong or missing reading, repeated and early
// statuses, bus-off (with or without the restart frame) and error-passive (as the host's controller
// would report them), and the host's interface down; a foot sensor board's silence, FAULT, or a
// cell without a reading.
//
// The inner backend must be configured and armed by the owner (arming it powers the drives).
// Construction is non-RT; receive, transmit, advance and inject are [RT]: no allocation.
#pragma once

#include <jointd/can/codec.hpp>
#include <jointd/hal/backend.hpp>
#include <jointd/hal/joint_map.hpp>
#include <jointd/socketcan/host_settings.hpp>

#include <jointd/settings/fields.hpp>

#include <array>
#include <cstdint>
#include <string>
#include <tuple>
#include <vector>

namespace jointd::can_board_sim {

// `hal.can_sim`, declared once.
struct BoardSettings {
  std::string inner;
  std::uint32_t watchdog_ticks = 2;
  std::uint32_t freeze_limit = 3;
  double supply_voltage = 48.0;

  static constexpr auto fields() {
    using S = BoardSettings;
    using settings::number;
    return std::tuple{
        settings::required(settings::text("inner", &S::inner,
                                          "the plant backend the boards drive (`sim`, `mujoco`, "
                                          "`mock`), configured from this same `hal` section")),
        number("watchdog_ticks", &S::watchdog_ticks, 1, 1000, "ticks",
               "periods without a command before an armed board latches a fault"),
        number("freeze_limit", &S::freeze_limit, 2, 1000, "",
               "commands in a row with one sequence number before a board latches a fault"),
        number("supply_voltage", &S::supply_voltage, 0.0, 63.5, "V",
               "reported in the boards' diagnostics"),
    };
  }
};

// Reads `hal.can_sim`: {inner: sim, watchdog_ticks: 2, freeze_limit: 3, supply_voltage: 48}.
BoardSettings parse_board_settings(const settings::ConfigSource& source);

enum class FaultKind : std::uint8_t {
  kSilence,          // the board transmits nothing (it still hears commands)
  kLateReplies,      // its replies leave `delay_ticks` periods late
  kCorruptFrames,    // its replies are malformed (a wrong length)
  kFrozenSequence,   // its status keeps echoing the sequence of when the fault began
  kLatch,            // it latches `bits` (e.g. kFaultOverCurrent) for the duration
  kNoReading,        // `channel` reports the sentinel (no reading)
  kWrongReading,     // `channel` reports `position` (rad) whatever the joint does
  kDuplicateStatus,  // each status goes out twice
  kEarlyStatus,      // each period it also sends a status of the next sequence, before its command
  kBusOff,           // bus-wide: error frame; nothing passes; restarted at the end
  kBusOffQuiet,      // kBusOff ended by `ip link set down/up`: no restart frame
  kLinkDown,         // bus-wide: the host's interface down (sends fail); back up, unannounced
  kErrorPassive,     // bus-wide: error-passive error frame; back to active at the end
  kFootSilence,      // the foot sensor board `board` sends nothing
  kFootFault,        // its frames carry FAULT
  kFootNoReading,    // its cell `channel` reads the sentinel (no reading)
};

struct Fault {
  FaultKind kind = FaultKind::kSilence;
  std::uint8_t board = 0;  // a foot sensor board's number for the foot kinds; bus-wide: ignored
  std::uint32_t duration_ticks = 1;
  std::uint32_t delay_ticks = 1;               // kLateReplies
  std::uint8_t bits = can::kFaultOverCurrent;  // kLatch
  std::uint8_t channel = 0;                    // kNoReading, kWrongReading; kFootNoReading: cell
  double position = 0;                         // rad, kWrongReading
};

// A foot sensor board on the bus: its number, and the inner backend's foot it reads
// (an index into its feet()).
struct FootSensorBoard {
  std::uint8_t board = 0;
  std::size_t plant_foot = 0;
};

// The foot sensor boards of `hal.socketcan.feet` (the host's declaration), each reading the
// plant's foot of its name; refused (settings::ConfigError) at an entry's `name` when the plant has
// no such foot, at its `cells` when the counts differ.
std::vector<FootSensorBoard> foot_sensor_boards(const settings::ConfigSource& source,
                                                const socketcan::HostSettings& host,
                                                const hal::Backend& plant);

// The outside view of one board, for tests.
struct BoardView {
  bool armed = false;          // commanded armed and no fault latched: outputs live
  std::uint8_t latched = 0;    // fault bits
  std::uint64_t commands = 0;  // command frames received
  std::uint64_t refused = 0;   // frames addressed to it that did not parse
};

class BoardSimulator {
 public:
  // `feet`: foot sensor boards, each answering every exchange's first command frame with the
  // inner backend's reading of its foot (docs/can-protocol.md, "Foot forces").
  BoardSimulator(const hal::HalConfig& hal, const BoardSettings& settings, hal::Backend& inner,
                 std::vector<FootSensorBoard> feet = {});

  // A frame seen on the bus. Commands are acted on and answered at once.
  void receive(const can_frame& frame) noexcept;
  // The next frame the boards put on the bus; false when there is none.
  bool transmit(can_frame& out) noexcept;
  // One period: watchdogs, outputs to the inner backend, its step, heartbeats, fault timers.
  void advance() noexcept;
  void inject(const Fault& fault) noexcept;

  bool bus_off() const noexcept { return ticks_ < bus_off_until_; }
  bool link_down() const noexcept { return ticks_ < link_down_until_; }
  BoardView board(std::size_t index) const noexcept;
  std::size_t board_count() const noexcept { return boards_.size(); }
  const hal::StateFrame& plant() const noexcept { return plant_; }  // the inner's latest read

 private:
  static constexpr std::size_t kQueue = 512;
  static constexpr std::size_t kChannels = can::kMaxPages * can::kChannelsPerPage;

  struct Board {
    can::BoardKind kind = can::BoardKind::kDcMotor;
    std::uint8_t pages = 1;
    std::array<int, kChannels> joint{};       // per channel, -1 = none
    std::array<double, kChannels> command{};  // V or rad, what the outputs get while armed
    bool armed = false;
    std::uint8_t latched = 0;
    std::uint32_t since_command = 0;
    bool has_sequence = false;
    std::uint8_t last_sequence = 0;
    std::uint32_t same_sequence = 0;
    bool version_ok = true;
    std::uint64_t commands = 0;
    std::uint64_t refused = 0;
    // Injected faults, as the tick they end at.
    std::uint64_t silent_until = 0, late_until = 0, corrupt_until = 0, frozen_until = 0,
                  latch_until = 0, reading_until = 0, duplicate_until = 0, early_until = 0;
    bool reading_missing = false;
    std::uint8_t reading_channel = 0;
    double reading = 0;
    std::uint32_t late_delay = 0;
    std::uint8_t frozen_echo = 0;
  };
  struct Delayed {
    std::uint64_t release = 0;
    can_frame frame{};
  };

  void on_command(const can::Address& at, const can::Command& command) noexcept;
  void latch(Board& board, std::uint8_t bits) noexcept;
  void hold(Board& board) noexcept;  // servo targets to where the servos are
  void send(std::size_t board, can_frame frame) noexcept;
  void push(const can_frame& frame) noexcept;
  void push_error(canid_t classes, std::uint8_t controller) noexcept;
  // inject's parts, by what the fault strikes: the bus (false for a fault of another kind), a
  // foot sensor board (false likewise), a motor board.
  bool inject_bus_fault(const Fault& fault, std::uint64_t until) noexcept;
  bool inject_foot_fault(const Fault& fault, std::uint64_t until) noexcept;
  void inject_board_fault(Board& board, const Fault& fault, std::uint64_t until) noexcept;
  void heartbeat(std::size_t board) noexcept;
  void send_foot_forces(std::uint8_t sequence) noexcept;
  can::Status status_of(const Board& board, std::uint8_t page,
                        std::uint8_t sequence) const noexcept;

  hal::Backend& inner_;
  BoardSettings settings_;
  std::vector<hal::JointInfo> joints_;
  std::vector<Board> boards_;
  std::uint32_t heartbeat_ticks_;

  std::vector<hal::JointState> joint_states_;
  std::vector<hal::BoardHealth> inner_health_;
  std::vector<hal::FootState> foot_states_;
  struct FootSensor {
    FootSensorBoard sensor;
    // Injected faults, as the tick they end at.
    std::uint64_t silent_until = 0, fault_until = 0, no_reading_until = 0;
    std::uint8_t no_reading_cell = 0;
  };

  hal::StateFrame plant_;
  std::vector<FootSensor> feet_;
  bool exchange_seen_ = false;
  std::uint8_t exchange_sequence_ = 0;  // of the last exchange the foot sensor boards answered
  std::vector<double> outputs_;

  std::array<can_frame, kQueue> outbox_{};
  std::size_t out_head_ = 0, out_size_ = 0;
  std::array<Delayed, kQueue> delayed_{};
  std::size_t delayed_head_ = 0, delayed_size_ = 0;

  std::uint64_t ticks_ = 0;
  std::uint64_t bus_off_until_ = 0;
  bool announce_restart_ = true;
  std::uint64_t link_down_until_ = 0;
  std::uint64_t passive_until_ = 0;
  bool passive_ = false;
};

}  // namespace jointd::can_board_sim
