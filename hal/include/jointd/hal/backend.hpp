// jointd HAL — the one seam between the daemon and joint hardware (real CAN boards, the Simbody
// GuRoo, a mock). The HAL knows joints, boards, motors and time; it knows nothing of controllers.
//
// Non-RT: configure (parses the backend's YAML, throws settings::ConfigError naming
// file:line:column and key). Arming is one API: request_arm/request_disarm, carried out over the
// next writes (arm_now and disarm_now below carry it out before and after the loop). [RT] read,
// write, advance: noexcept, no allocation, no
// locks, no blocking I/O beyond the backend's own bounded deadline. A lockstep backend advances
// simulated time by exactly one control period in advance(); a real-time backend's advance() does
// nothing and the daemon's clock sleeps instead.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <jointd/settings/config_source.hpp>

namespace jointd::hal {

enum class ActuatorKind : std::uint8_t {
  kDcMotor,  // command is a motor voltage (V)
  kServo,    // command is a position target (rad)
};

struct JointInfo {
  std::string name;
  ActuatorKind actuator = ActuatorKind::kDcMotor;
  std::uint8_t board = 0;    // motor board index
  std::uint8_t channel = 0;  // on that board: 0..2 for DC motors, 0..5 on a servo board
  double command_limit = 0;  // |command| never exceeds this (V for motors, rad range for servos)
  double position_min = 0;   // joint range (rad)
  double position_max = 0;
};

struct JointState {
  double position = 0;  // rad, as the encoder reports it (quantised, delayed)
  double velocity = 0;  // rad/s
  double current = 0;   // A
  bool valid = false;   // false when the joint's board is stale or faulted
};

struct BoardHealth {
  bool online = false;
  bool armed = false;
  std::uint32_t fault_bits = 0;   // backend-specific, 0 = healthy
  std::uint64_t stale_ticks = 0;  // consecutive ticks without a fresh status
  std::uint64_t frames_lost = 0;  // lifetime count
};

// Body attitude where the backend can measure it (the simulator always; the robot with an IMU).
// The position on the floor and the heading only where the backend knows them (the simulator).
struct BaseState {
  bool valid = false;
  double roll = 0;      // rad
  double pitch = 0;     // rad
  double height = 0;    // m, pelvis above ground
  bool placed = false;  // x, y and yaw are known
  double x = 0;         // m, pelvis in the world frame
  double y = 0;         // m
  double yaw = 0;       // rad, about the world's z
};

// A foot's load cells: each a point on the sole carrying a normal force. Fixed at configure.
inline constexpr std::size_t kMaxFootCells = 8;
struct FootInfo {
  std::string name;       // "l_foot": a foot's name, as the config and the reports say it
  std::string link;       // the URDF link the cells sit on (its frame holds their positions)
  std::size_t cells = 0;  // cells in use, at most kMaxFootCells
  std::array<std::array<double, 3>, kMaxFootCells> cell_position{};  // m, in the link's frame
  double cell_limit = 0;  // N, a cell reads at most this (its saturation)
};

// A foot's load-cell reading, one force per cell of its FootInfo.
struct FootState {
  bool valid = false;                         // false when the sensor is stale or faulted
  std::array<double, kMaxFootCells> force{};  // N, along the sole's normal, >= 0
};

// One tick's view of the hardware. Spans point into storage the caller owns and sized from
// joints() and board_count() once, before the RT loop starts.
struct StateFrame {
  double time = 0;  // s, backend time of the sample
  std::span<JointState> joints;
  std::span<BoardHealth> boards;
  BaseState base;
  std::span<FootState> feet;  // sized from feet(); empty when the backend has no foot sensors
};

struct CommandFrame {
  std::span<const double> commands;  // one per joint, in the units of its ActuatorKind
};

// Where the drives are, as the backend sees them (Backend::drives).
enum class Drives : std::uint8_t {
  kDisarmed,  // not driving; arms only on request
  kArming,    // a request is being carried out (a real bus synchronises with its boards first)
  kArmed,     // commands drive the joints
  kSafe,      // a fault stopped every drive; the backend recovers by itself when it is gone
  kLatched,   // a fault stopped every drive and the backend gave up recovering: an operator arms
};

// One of a backend's own counters (the CAN host's lost frames, recoveries, ...), for stats and
// the run report. key and doc point at static storage.
struct CounterReading {
  std::string_view key;
  std::string_view doc;
  std::uint64_t value = 0;
};

class Backend {
 public:
  virtual ~Backend() = default;

  virtual void configure(const settings::ConfigSource& config) = 0;
  virtual std::span<const JointInfo> joints() const = 0;
  virtual std::size_t board_count() const = 0;
  // The feet's load cells, where the backend has them (after configure); none by default.
  virtual std::span<const FootInfo> feet() const { return {}; }
  virtual double period() const = 0;  // s, the joint-loop period (0.004 for GuRoo)

  virtual void read(StateFrame& out) noexcept = 0;
  virtual void write(const CommandFrame& commands) noexcept = 0;
  virtual void advance() noexcept {}

  // [RT] Arming and disarming, from the loop thread while it runs (the operator's drives.arm and
  // drives.disarm) or through arm_now and disarm_now before and after it. A request is carried
  // out over the next write()s (a real bus synchronises with its boards first); drives() tells how
  // far it got.
  virtual void request_arm() noexcept = 0;
  virtual void request_disarm() noexcept = 0;
  virtual Drives drives() const noexcept = 0;
  // Why the drives did not arm on request (not configured, a latched fault, the boards that did
  // not answer), for a person; empty when nothing stands in the way.
  virtual std::string arming_refusal() const = 0;

  // Async-signal-safe, from a fatal-signal handler: stop every drive now with what was prepared
  // at configure (no allocation, no locks; write(2) and the like only). Nothing else of the
  // backend runs after it.
  virtual void emergency_stop() noexcept {}
  // Whether commands move real hardware: then the daemon waits for an operator to arm by
  // default and a refused SCHED_FIFO or mlockall is an error.
  virtual bool drives_hardware() const noexcept { return false; }
  // [any thread] The backend's own counters: fills `out` (at most its size), returns how many.
  virtual std::size_t read_counters(std::span<CounterReading> out) const noexcept {
    (void)out;
    return 0;
  }
};

// Before the loop runs (the daemon's start, a test's rig): request_arm(), then exchanges of no
// command until the drives are armed or the backend gives up, one a period where they move real
// hardware (its boards keep wall-clock time). False with the backend's arming_refusal().
bool arm_now(Backend& backend, std::string& why_not);
// After the loop: request_disarm(), told to the drives at once by one exchange of no command.
void disarm_now(Backend& backend) noexcept;

using BackendFactory = std::function<std::unique_ptr<Backend>()>;

// Backends register by name ("sim", "socketcan", "mock"); the daemon wires which exist.
class Registry {
 public:
  void add(std::string name, BackendFactory factory);
  std::unique_ptr<Backend> create(
      std::string_view name) const;  // throws settings::ConfigError if unknown
  std::vector<std::string> names() const;

 private:
  std::vector<std::pair<std::string, BackendFactory>> factories_;
};

}  // namespace jointd::hal
