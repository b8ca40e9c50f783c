#include <jointd/socketcan/host_safety.hpp>

#include <algorithm>

namespace jointd::socketcan {

namespace {

bool any_fault(const SafetyStatus& status, const BoardFindings& findings) noexcept {
  return findings.any_fault || status.bus_off || status.network_down;
}

// This exchange completes resync_ticks clean exchanges in a row.
bool resync_done(const SafetyStatus& status, const BoardFindings& findings,
                 const SafetyRules& rules) noexcept {
  const std::uint32_t clean = findings.all_clean ? status.clean_exchanges + 1 : 0;
  return !any_fault(status, findings) && clean >= rules.resync_ticks;
}

bool has(SafetyActions actions, SafetyActions bit) noexcept {
  return (actions & bit) != 0;
}

// The machine's own share of a row's actions.
void apply_own(SafetyStatus& status, SafetyActions actions,
               const BoardFindings& findings) noexcept {
  if (has(actions, kResetClean)) status.clean_exchanges = 0;
  if (has(actions, kAdvanceClean))
    status.clean_exchanges = findings.all_clean ? status.clean_exchanges + 1 : 0;
  if (has(actions, kRecordRearm)) {
    status.rearm_at[status.rearms % kMaxRearmsLimit] = status.exchange;
    ++status.rearms;
  }
  if (has(actions, kForgetRearms)) status.rearms = 0;
  if (has(actions, kSetBusOff)) status.bus_off = true;
  if (has(actions, kClearBusOff)) status.bus_off = false;
  if (has(actions, kSetNetworkDown)) status.network_down = true;
  if (has(actions, kClearNetworkDown)) status.network_down = false;
  if (has(actions, kSetPassive)) status.error_passive = true;
  if (has(actions, kClearPassive)) status.error_passive = false;
}

}  // namespace

std::uint32_t rearms_in_window(const SafetyStatus& status, const SafetyRules& rules) noexcept {
  const std::uint32_t kept = std::min(status.rearms, kMaxRearmsLimit);
  std::uint32_t recent = 0;
  while (recent < kept &&
         status.exchange - status.rearm_at[(status.rearms - 1 - recent) % kMaxRearmsLimit] <
             rules.rearm_window_exchanges) {
    ++recent;
  }
  return recent;
}

bool rearm_left(const SafetyStatus& status, const SafetyRules& rules) noexcept {
  return rearms_in_window(status, rules) < std::min(rules.max_rearms, kMaxRearmsLimit);
}

bool guard_holds(Guard guard, const SafetyStatus& status, const BoardFindings& findings,
                 const SafetyRules& rules) noexcept {
  const bool fault = any_fault(status, findings);
  const bool bus_down = status.bus_off || status.network_down;
  switch (guard) {
    case Guard::kAlways:
      return true;
    case Guard::kFault:
      return fault;
    case Guard::kFaultBusUp:
      return fault && !bus_down;
    case Guard::kBusDown:
      return bus_down;
    case Guard::kBusUp:
      return !bus_down;
    case Guard::kNoFault:
      return !fault;
    case Guard::kResyncPending:
      return !fault && !resync_done(status, findings, rules);
    case Guard::kResyncDone:
      return resync_done(status, findings, rules);
    case Guard::kRearmLeftBusUp:
      return fault && !bus_down && rearm_left(status, rules);
    case Guard::kRearmLeftBusDown:
      return bus_down && rearm_left(status, rules);
    case Guard::kRearmLeft:
      return fault && rearm_left(status, rules);
    case Guard::kRearmsSpent:
      return fault && !rearm_left(status, rules);
    case Guard::kPassive:
      return status.error_passive;
    case Guard::kActive:
      return !status.error_passive;
  }
  return false;
}

SafetyStep safety_step(const SafetyStatus& status, SafetyEvent event, const BoardFindings& findings,
                       const SafetyRules& rules) noexcept {
  SafetyStep step{status, 0, -1};
  if (event == SafetyEvent::kCommandsDue) ++step.next.exchange;
  for (std::size_t row = 0; row < kSafetyTransitions.size(); ++row) {
    const SafetyTransition& t = kSafetyTransitions[row];
    if (t.event != event || (t.from & in(step.next.state)) == 0 ||
        !guard_holds(t.guard, step.next, findings, rules)) {
      continue;
    }
    if (t.to) step.next.state = *t.to;
    apply_own(step.next, t.actions, findings);
    step.actions = t.actions;
    step.row = static_cast<int>(row);
    break;
  }
  return step;
}

HostMode host_mode(SafetyState state) noexcept {
  switch (state) {
    case SafetyState::kDisarmed:
      return HostMode::kDisarmed;
    case SafetyState::kArmed:
      return HostMode::kArmed;
    case SafetyState::kSafe:
    case SafetyState::kArmingSafe:
      return HostMode::kSafe;
    case SafetyState::kRecovering:
    case SafetyState::kArming:
      return HostMode::kRecovering;
    case SafetyState::kLatched:
      return HostMode::kLatched;
  }
  return HostMode::kDisarmed;
}

std::string_view name(SafetyState state) noexcept {
  static constexpr std::string_view kNames[] = {"disarmed", "armed",       "safe",   "recovering",
                                                "arming",   "arming-safe", "latched"};
  return kNames[static_cast<std::size_t>(state)];
}

std::string_view name(SafetyEvent event) noexcept {
  static constexpr std::string_view kNames[] = {
      "arm request",     "arm given up",  "disarm request", "commands due", "frames drained",
      "exchange closed", "bus-off",       "bus restarted",  "network down", "bus answered",
      "error passive",   "error warning", "back to active"};
  return kNames[static_cast<std::size_t>(event)];
}

std::string_view name(Guard guard) noexcept {
  static constexpr std::string_view kNames[] = {"",
                                                "fault",
                                                "fault, bus up",
                                                "bus down",
                                                "bus up",
                                                "no fault",
                                                "resync pending",
                                                "resync done",
                                                "fault, bus up, re-arm left",
                                                "bus down, re-arm left",
                                                "fault, re-arm left",
                                                "fault, re-arms spent",
                                                "passive",
                                                "active"};
  return kNames[static_cast<std::size_t>(guard)];
}

std::string_view action_name(std::size_t bit) noexcept {
  static constexpr std::string_view kNames[kSafetyActionCount] = {
      "send armed",         "send disarmed",    "request clear",      "log faults",
      "log recovered",      "log latched",      "log error passive",  "log bus warning",
      "log back to active", "count safe entry", "count recovery",     "count latch",
      "count arming fault", "resync positions", "forget disarms",     "reset clean",
      "advance clean",      "record re-arm",    "forget re-arms",     "set bus-off",
      "clear bus-off",      "set network down", "clear network down", "set passive",
      "clear passive"};
  return bit < kSafetyActionCount ? kNames[bit] : std::string_view("?");
}

}  // namespace jointd::socketcan
