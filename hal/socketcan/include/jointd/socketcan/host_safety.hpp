// The host's safety state machine, pure: events in (an exchange's phases with what the boards
// said, the bus's condition, arm and disarm requests), the next state and actions out (what the
// commands carry, what to log, count and re-synchronise). No I/O, no clock, no allocation: CanHost
// feeds it and carries the actions out. Every transition is a row of kSafetyTransitions, and for
// every state, event and input exactly one row applies (tests/can/host_safety_test.cpp checks it
// against the rules the host had before the table, and the table in docs/can-protocol.md).
//
// States: the host starts disarmed and arms only on request (arming: disarmed exchanges until
// every board stayed clean for resync_ticks of them). A fault found when an exchange's late
// frames are drained or when it closes puts every board in the safe state; once every cause is
// gone it recovers (CLEAR_FAULT, resync_ticks clean exchanges) and re-arms by itself — at most
// max_rearms times in a sliding window of rearm_window exchanges. A fault with that budget spent
// latches: every board stays disarmed until an operator arms (an arm request clears the latch and
// the budget). A fault while arming goes to "arming, safe": counted, not logged (the refused arming
// reports it). The bus counts as back when the kernel says the controller
// restarted or when a board answers a command of this exchange (the evidence that works after
// `ip link set down/up`, which sends no restart frame).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace jointd::socketcan {

// What the host reports (CanHost::mode); the machine's states map onto it.
enum class HostMode : std::uint8_t { kDisarmed, kArmed, kSafe, kRecovering, kLatched };

enum class SafetyState : std::uint8_t {
  kDisarmed,
  kArmed,
  kSafe,
  kRecovering,
  kArming,      // an arming synchronising: reported as kRecovering
  kArmingSafe,  // a fault while arming: reported as kSafe
  kLatched,     // a fault with the re-arm budget spent: disarmed until an operator arms
};
inline constexpr std::size_t kSafetyStateCount = 7;

enum class SafetyEvent : std::uint8_t {
  kArmRequest,
  kArmGivenUp,  // an arming ran out of attempts
  kDisarmRequest,
  kCommandsDue,     // an exchange begins: what this tick's commands carry (the machine's clock)
  kFramesDrained,   // what came since the last deadline is in: a fault stops this tick's commands
  kExchangeClosed,  // the reply deadline passed (or every reply is in)
  kBusOff,
  kBusRestarted,
  kNetworkDown,  // a send or receive found the interface down
  kBusAnswered,  // a board answered a command of this exchange: the bus works both ways
  kErrorPassive,
  kErrorWarning,  // error counters high or controller overflow
  kBackToActive,
};
inline constexpr std::size_t kSafetyEventCount = 13;

// The boards' side of an exchange (kFramesDrained, kExchangeClosed); the bus's side the machine
// keeps itself from the bus events.
struct BoardFindings {
  bool any_fault = false;  // a board lost, reporting a fault, of another protocol, or disarmed
  bool all_clean = false;  // every board heard (heartbeat, right protocol), answered, no fault
};

// The most automatic re-arms a window can allow (the range of max_rearms).
inline constexpr std::uint32_t kMaxRearmsLimit = 16;

// The machine's whole state: the table's state plus its extended variables.
struct SafetyStatus {
  SafetyState state = SafetyState::kDisarmed;
  std::uint32_t clean_exchanges = 0;  // in a row, while recovering or arming
  bool bus_off = false;
  bool network_down = false;
  bool error_passive = false;
  std::uint64_t exchange = 0;  // exchanges begun: the machine's clock
  // The exchanges of the latest automatic re-arms (a ring; `rearms` recorded since the last arm
  // request).
  std::array<std::uint64_t, kMaxRearmsLimit> rearm_at{};
  std::uint32_t rearms = 0;
};

struct SafetyRules {
  std::uint32_t resync_ticks = 3;
  std::uint32_t max_rearms = 3;  // automatic re-arms in a window; 0: every fault latches
  std::uint64_t rearm_window_exchanges = 15000;  // 60 s at 250 Hz
};

enum class Guard : std::uint8_t {
  kAlways,
  kFault,       // a board fault, bus-off or the interface down
  kFaultBusUp,  // a board fault with the bus up: a CLEAR_FAULT can get through
  kBusDown,     // bus-off or the interface down (a fault too)
  kBusUp,       // neither
  kNoFault,
  kResyncPending,     // no fault, and not yet resync_ticks clean exchanges in a row
  kResyncDone,        // no fault, and this one makes resync_ticks clean exchanges in a row
  kRearmLeftBusUp,    // kFaultBusUp, and the window allows another automatic re-arm
  kRearmLeftBusDown,  // kBusDown, and the window allows another automatic re-arm
  kRearmLeft,         // kFault, and the window allows another automatic re-arm
  kRearmsSpent,       // kFault, and max_rearms re-arms already in the window: latch
  kPassive,           // the bus is error-passive
  kActive,
};
inline constexpr std::size_t kGuardCount = 14;

// A transition's actions, a bit each. CanHost carries out the first group; the machine applies
// the second to its own variables.
using SafetyActions = std::uint32_t;
inline constexpr SafetyActions kSendArmed = 1u << 0;     // this tick's commands carry ARM ...
inline constexpr SafetyActions kSendDisarmed = 1u << 1;  // ... or not (decided by one of them)
inline constexpr SafetyActions kRequestClear = 1u << 2;  // ... and CLEAR_FAULT
inline constexpr SafetyActions kLogFaults = 1u << 3;     // "safe state": the bus, each board
inline constexpr SafetyActions kLogRecovered = 1u << 4;
inline constexpr SafetyActions kLogLatched = 1u << 5;
inline constexpr SafetyActions kLogErrorPassive = 1u << 6;
inline constexpr SafetyActions kLogBusWarning = 1u << 7;
inline constexpr SafetyActions kLogBackToActive = 1u << 8;
inline constexpr SafetyActions kCountSafeEntry = 1u << 9;
inline constexpr SafetyActions kCountRecovery = 1u << 10;
inline constexpr SafetyActions kCountLatch = 1u << 11;
inline constexpr SafetyActions kCountArmingFault = 1u << 12;
inline constexpr SafetyActions kResyncPositions = 1u << 13;  // velocities restart from fresh ones
inline constexpr SafetyActions kForgetDisarms = 1u << 14;    // unexpected disarms: reported
inline constexpr SafetyActions kResetClean = 1u << 15;
inline constexpr SafetyActions kAdvanceClean = 1u << 16;  // +1 if every board was clean, else 0
inline constexpr SafetyActions kRecordRearm = 1u << 17;   // an automatic re-arm, now
inline constexpr SafetyActions kForgetRearms = 1u << 18;  // an operator armed: a fresh budget
inline constexpr SafetyActions kSetBusOff = 1u << 19;
inline constexpr SafetyActions kClearBusOff = 1u << 20;
inline constexpr SafetyActions kSetNetworkDown = 1u << 21;
inline constexpr SafetyActions kClearNetworkDown = 1u << 22;
inline constexpr SafetyActions kSetPassive = 1u << 23;
inline constexpr SafetyActions kClearPassive = 1u << 24;
inline constexpr std::size_t kSafetyActionCount = 25;
// The actions CanHost carries out (the rest are the machine's own).
inline constexpr SafetyActions kShellActions = (kForgetDisarms << 1) - 1;

// The states a row applies to, a bit per SafetyState.
using StateSet = std::uint8_t;
constexpr StateSet in(SafetyState state) noexcept {
  return static_cast<StateSet>(1u << static_cast<unsigned>(state));
}
template <class... States>
constexpr StateSet in(SafetyState first, States... more) noexcept {
  return static_cast<StateSet>(in(first) | in(more...));
}
inline constexpr StateSet kEveryState = (1u << kSafetyStateCount) - 1;
constexpr StateSet all_but(StateSet states) noexcept {
  return static_cast<StateSet>(kEveryState & ~states);
}
inline constexpr std::optional<SafetyState> kStay = std::nullopt;

struct SafetyTransition {
  StateSet from;
  SafetyEvent event;
  Guard guard;
  std::optional<SafetyState> to;  // kStay: the state does not change
  SafetyActions actions;
};

namespace detail {
inline constexpr SafetyActions kEnterSafe = kForgetDisarms | kResetClean;
inline constexpr SafetyActions kStopAndLog = kLogFaults | kCountSafeEntry | kEnterSafe;
inline constexpr SafetyActions kStopAndLatch = kStopAndLog | kLogLatched | kCountLatch;
inline constexpr SafetyActions kArmingFault = kEnterSafe | kCountArmingFault;
inline constexpr SafetyActions kFinishRecovery =
    kResyncPositions | kCountRecovery | kLogRecovered | kRecordRearm;

consteval auto safety_transitions() {
  using enum SafetyState;
  using enum SafetyEvent;
  using enum Guard;
  using Row = SafetyTransition;
  // clang-format off
  return std::array{
    // An exchange begins: what its commands carry.
    Row{in(kDisarmed, kLatched), kCommandsDue, kAlways, kStay, kSendDisarmed},
    Row{in(kArmed), kCommandsDue, kAlways, kStay, kSendArmed},
    Row{in(kSafe, kArmingSafe), kCommandsDue, kBusUp, kStay, kSendDisarmed | kRequestClear},
    Row{in(kSafe, kArmingSafe), kCommandsDue, kBusDown, kStay, kSendDisarmed},
    Row{in(kRecovering, kArming), kCommandsDue, kAlways, kStay, kSendDisarmed | kRequestClear},
    // A fault that came between exchanges: this tick's commands already go out safe.
    Row{in(kArmed, kRecovering), kFramesDrained, kRearmLeftBusUp, kSafe, kStopAndLog | kSendDisarmed | kRequestClear},
    Row{in(kArmed, kRecovering), kFramesDrained, kRearmLeftBusDown, kSafe, kStopAndLog | kSendDisarmed},
    Row{in(kArmed, kRecovering), kFramesDrained, kRearmsSpent, kLatched, kStopAndLatch | kSendDisarmed},
    Row{in(kArming), kFramesDrained, kFaultBusUp, kArmingSafe, kArmingFault | kSendDisarmed | kRequestClear},
    Row{in(kArming), kFramesDrained, kBusDown, kArmingSafe, kArmingFault | kSendDisarmed},
    Row{in(kArmed, kRecovering, kArming), kFramesDrained, kNoFault, kStay, 0},
    Row{in(kDisarmed, kSafe, kArmingSafe, kLatched), kFramesDrained, kAlways, kStay, 0},
    // The exchange closed: its findings decide.
    Row{in(kDisarmed, kLatched), kExchangeClosed, kAlways, kStay, 0},
    Row{in(kArmed, kRecovering), kExchangeClosed, kRearmLeft, kSafe, kStopAndLog},
    Row{in(kArmed, kRecovering), kExchangeClosed, kRearmsSpent, kLatched, kStopAndLatch},
    Row{in(kArmed), kExchangeClosed, kNoFault, kStay, 0},
    Row{in(kRecovering, kArming), kExchangeClosed, kResyncPending, kStay, kAdvanceClean},
    Row{in(kRecovering), kExchangeClosed, kResyncDone, kArmed, kFinishRecovery},
    Row{in(kSafe, kArmingSafe), kExchangeClosed, kFault, kStay, 0},
    Row{in(kSafe), kExchangeClosed, kNoFault, kRecovering, kResetClean},
    Row{in(kArming), kExchangeClosed, kFault, kArmingSafe, kArmingFault},
    Row{in(kArming), kExchangeClosed, kResyncDone, kArmed, kResyncPositions},
    Row{in(kArmingSafe), kExchangeClosed, kNoFault, kArming, kResetClean},
    // Requests. Arming clears a latch and the re-arm budget; a disarm keeps a latch.
    Row{in(kArmed), kArmRequest, kAlways, kStay, 0},
    Row{all_but(in(kArmed)), kArmRequest, kAlways, kArming, kResetClean | kForgetRearms},
    Row{in(kArming, kArmingSafe), kArmGivenUp, kAlways, kDisarmed, 0},
    Row{all_but(in(kArming, kArmingSafe)), kArmGivenUp, kAlways, kStay, 0},
    Row{all_but(in(kLatched)), kDisarmRequest, kAlways, kDisarmed, 0},
    Row{in(kLatched), kDisarmRequest, kAlways, kStay, 0},
    // The bus's condition, in any state.
    Row{kEveryState, kBusOff, kAlways, kStay, kSetBusOff},
    Row{kEveryState, kBusRestarted, kAlways, kStay, kClearBusOff},
    Row{kEveryState, kNetworkDown, kAlways, kStay, kSetNetworkDown},
    Row{kEveryState, kBusAnswered, kAlways, kStay, kClearBusOff | kClearNetworkDown},
    Row{kEveryState, kErrorPassive, kActive, kStay, kSetPassive | kLogErrorPassive},
    Row{kEveryState, kErrorPassive, kPassive, kStay, 0},
    Row{kEveryState, kErrorWarning, kActive, kStay, kLogBusWarning},
    Row{kEveryState, kErrorWarning, kPassive, kStay, 0},
    Row{kEveryState, kBackToActive, kPassive, kStay, kClearPassive | kLogBackToActive},
    Row{kEveryState, kBackToActive, kActive, kStay, 0},
  };
  // clang-format on
}
}  // namespace detail

// Every transition of the machine, one row each; the first row whose states, event and guard
// match applies (exactly one does: tested).
inline constexpr auto kSafetyTransitions = detail::safety_transitions();

struct SafetyStep {
  SafetyStatus next;
  SafetyActions actions = 0;
  int row = -1;  // of kSafetyTransitions; -1 if none applied (the table is total: never)
};

// The automatic re-arms within the window, now.
std::uint32_t rearms_in_window(const SafetyStatus& status, const SafetyRules& rules) noexcept;
// Whether the window allows another automatic re-arm now.
bool rearm_left(const SafetyStatus& status, const SafetyRules& rules) noexcept;
// Whether `guard` holds for `status` and `findings`.
bool guard_holds(Guard guard, const SafetyStatus& status, const BoardFindings& findings,
                 const SafetyRules& rules) noexcept;
// The first row for (status.state, event) whose guard holds, applied; kCommandsDue also advances
// the machine's clock.
SafetyStep safety_step(const SafetyStatus& status, SafetyEvent event, const BoardFindings& findings,
                       const SafetyRules& rules) noexcept;
HostMode host_mode(SafetyState state) noexcept;

// Names for the docs' table and test messages.
std::string_view name(SafetyState state) noexcept;
std::string_view name(SafetyEvent event) noexcept;
std::string_view name(Guard guard) noexcept;
std::string_view action_name(std::size_t bit) noexcept;

// The machine with its state: CanHost's, on the RT path.
class HostSafety {
 public:
  explicit HostSafety(const SafetyRules& rules) noexcept : rules_(rules) {}

  SafetyActions on(SafetyEvent event, const BoardFindings& findings = {}) noexcept {
    const SafetyStep step = safety_step(status_, event, findings, rules_);
    status_ = step.next;
    return step.actions;
  }

  const SafetyStatus& status() const noexcept { return status_; }
  const SafetyRules& rules() const noexcept { return rules_; }
  HostMode mode() const noexcept { return host_mode(status_.state); }
  bool bus_down() const noexcept { return status_.bus_off || status_.network_down; }

 private:
  SafetyRules rules_;
  SafetyStatus status_;
};

}  // namespace jointd::socketcan
