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
// gone it recovers (CLEAR_FAULT, resync_ticks clean exchanges) and re-arms with auto_rearm.
// A fault while arming goes to "arming, safe": no log and no count, arm() reports its failure.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string_view>

namespace jointd::socketcan {

// What the host reports (CanHost::mode); the machine's states map onto it.
enum class HostMode : std::uint8_t { kDisarmed, kArmed, kSafe, kRecovering };

enum class SafetyState : std::uint8_t {
  kDisarmed,
  kArmed,
  kSafe,
  kRecovering,
  kArming,      // arm() synchronising: reported as kRecovering
  kArmingSafe,  // a fault while arming: reported as kSafe
};
inline constexpr std::size_t kSafetyStateCount = 6;

enum class SafetyEvent : std::uint8_t {
  kArmRequest,
  kArmGivenUp,  // arm() ran out of attempts
  kDisarmRequest,
  kCommandsDue,     // an exchange begins: what this tick's commands carry
  kFramesDrained,   // what came since the last deadline is in: a fault stops this tick's commands
  kExchangeClosed,  // the reply deadline passed (or every reply is in)
  kBusOff,
  kBusRestarted,
  kNetworkDown,  // a send or receive found the interface down
  kNetworkUp,    // a command frame went out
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

// The machine's whole state: the table's state plus its extended variables.
struct SafetyStatus {
  SafetyState state = SafetyState::kDisarmed;
  std::uint32_t clean_exchanges = 0;  // in a row, while recovering or arming
  bool bus_off = false;
  bool network_down = false;
  bool error_passive = false;
};

struct SafetyRules {
  std::uint32_t resync_ticks = 3;
  bool auto_rearm = true;
};

enum class Guard : std::uint8_t {
  kAlways,
  kFault,       // a board fault, bus-off or the interface down
  kFaultBusUp,  // a board fault with the bus up: a CLEAR_FAULT can get through
  kBusDown,     // bus-off or the interface down (a fault too)
  kBusUp,       // neither
  kNoFault,
  kResyncPending,  // no fault, and not yet resync_ticks clean exchanges in a row
  kResyncDone,     // no fault, and this one makes resync_ticks clean exchanges in a row
  kResyncRearm,    // kResyncDone with auto_rearm
  kResyncStay,     // kResyncDone without auto_rearm
  kPassive,        // the bus is error-passive
  kActive,
};
inline constexpr std::size_t kGuardCount = 12;

// A transition's actions, a bit each. CanHost carries out the first group; the machine applies
// the second to its own variables.
using SafetyActions = std::uint32_t;
inline constexpr SafetyActions kSendArmed = 1u << 0;     // this tick's commands carry ARM ...
inline constexpr SafetyActions kSendDisarmed = 1u << 1;  // ... or not (decided by one of them)
inline constexpr SafetyActions kRequestClear = 1u << 2;  // ... and CLEAR_FAULT
inline constexpr SafetyActions kLogFaults = 1u << 3;     // "safe state" per board with a fault
inline constexpr SafetyActions kLogRecoveredArmed = 1u << 4;
inline constexpr SafetyActions kLogRecoveredDisarmed = 1u << 5;
inline constexpr SafetyActions kLogErrorPassive = 1u << 6;
inline constexpr SafetyActions kLogBusWarning = 1u << 7;
inline constexpr SafetyActions kLogBackToActive = 1u << 8;
inline constexpr SafetyActions kCountSafeEntry = 1u << 9;
inline constexpr SafetyActions kCountRecovery = 1u << 10;
inline constexpr SafetyActions kResyncPositions = 1u << 11;  // velocities restart from fresh ones
inline constexpr SafetyActions kForgetDisarms = 1u << 12;    // unexpected disarms: reported
inline constexpr SafetyActions kResetClean = 1u << 13;
inline constexpr SafetyActions kAdvanceClean = 1u << 14;  // +1 if every board was clean, else 0
inline constexpr SafetyActions kSetBusOff = 1u << 15;
inline constexpr SafetyActions kClearBusOff = 1u << 16;
inline constexpr SafetyActions kSetNetworkDown = 1u << 17;
inline constexpr SafetyActions kClearNetworkDown = 1u << 18;
inline constexpr SafetyActions kSetPassive = 1u << 19;
inline constexpr SafetyActions kClearPassive = 1u << 20;
inline constexpr std::size_t kSafetyActionCount = 21;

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
inline constexpr SafetyActions kFinishRecovery = kResyncPositions | kCountRecovery;

consteval auto safety_transitions() {
  using enum SafetyState;
  using enum SafetyEvent;
  using enum Guard;
  using Row = SafetyTransition;
  // clang-format off
  return std::array{
    // An exchange begins: what its commands carry.
    Row{in(kDisarmed), kCommandsDue, kAlways, kStay, kSendDisarmed},
    Row{in(kArmed), kCommandsDue, kAlways, kStay, kSendArmed},
    Row{in(kSafe, kArmingSafe), kCommandsDue, kBusUp, kStay, kSendDisarmed | kRequestClear},
    Row{in(kSafe, kArmingSafe), kCommandsDue, kBusDown, kStay, kSendDisarmed},
    Row{in(kRecovering, kArming), kCommandsDue, kAlways, kStay, kSendDisarmed | kRequestClear},
    // A fault that came between exchanges: this tick's commands already go out safe.
    Row{in(kArmed, kRecovering), kFramesDrained, kFaultBusUp, kSafe, kStopAndLog | kSendDisarmed | kRequestClear},
    Row{in(kArmed, kRecovering), kFramesDrained, kBusDown, kSafe, kStopAndLog | kSendDisarmed},
    Row{in(kArming), kFramesDrained, kFaultBusUp, kArmingSafe, kEnterSafe | kSendDisarmed | kRequestClear},
    Row{in(kArming), kFramesDrained, kBusDown, kArmingSafe, kEnterSafe | kSendDisarmed},
    Row{in(kArmed, kRecovering, kArming), kFramesDrained, kNoFault, kStay, 0},
    Row{in(kDisarmed, kSafe, kArmingSafe), kFramesDrained, kAlways, kStay, 0},
    // The exchange closed: its findings decide.
    Row{in(kDisarmed), kExchangeClosed, kAlways, kStay, 0},
    Row{in(kArmed, kRecovering), kExchangeClosed, kFault, kSafe, kStopAndLog},
    Row{in(kArmed), kExchangeClosed, kNoFault, kStay, 0},
    Row{in(kRecovering, kArming), kExchangeClosed, kResyncPending, kStay, kAdvanceClean},
    Row{in(kRecovering), kExchangeClosed, kResyncRearm, kArmed, kFinishRecovery | kLogRecoveredArmed},
    Row{in(kRecovering), kExchangeClosed, kResyncStay, kDisarmed, kFinishRecovery | kLogRecoveredDisarmed},
    Row{in(kSafe, kArmingSafe), kExchangeClosed, kFault, kStay, 0},
    Row{in(kSafe), kExchangeClosed, kNoFault, kRecovering, kResetClean},
    Row{in(kArming), kExchangeClosed, kFault, kArmingSafe, kEnterSafe},
    Row{in(kArming), kExchangeClosed, kResyncDone, kArmed, kResyncPositions},
    Row{in(kArmingSafe), kExchangeClosed, kNoFault, kArming, kResetClean},
    // Requests.
    Row{in(kArmed), kArmRequest, kAlways, kStay, 0},
    Row{all_but(in(kArmed)), kArmRequest, kAlways, kArming, kResetClean},
    Row{in(kArming, kArmingSafe), kArmGivenUp, kAlways, kDisarmed, 0},
    Row{all_but(in(kArming, kArmingSafe)), kArmGivenUp, kAlways, kStay, 0},
    Row{kEveryState, kDisarmRequest, kAlways, kDisarmed, 0},
    // The bus's condition, in any state.
    Row{kEveryState, kBusOff, kAlways, kStay, kSetBusOff},
    Row{kEveryState, kBusRestarted, kAlways, kStay, kClearBusOff},
    Row{kEveryState, kNetworkDown, kAlways, kStay, kSetNetworkDown},
    Row{kEveryState, kNetworkUp, kAlways, kStay, kClearNetworkDown},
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

// Whether `guard` holds for `status` and `findings`.
bool guard_holds(Guard guard, const SafetyStatus& status, const BoardFindings& findings,
                 const SafetyRules& rules) noexcept;
// The first row for (status.state, event) whose guard holds, applied.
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
  HostMode mode() const noexcept { return host_mode(status_.state); }
  bool bus_down() const noexcept { return status_.bus_off || status_.network_down; }

 private:
  SafetyRules rules_;
  SafetyStatus status_;
};

}  // namespace jointd::socketcan
