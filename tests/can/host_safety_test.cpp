// The host's safety state machine, exhaustively: for every state, event and input (the boards'
// findings, the bus's condition, the clean exchanges so far, the rules) exactly one row of the
// table applies, and its outcome is the one CanHost's rules gave before they became a table (the
// reference below, written as that code was: a mode, an arming flag, the bus flags). Every row is
// reached by some input, and docs/can-protocol.md shows the table as it is.
#include <gtest/gtest.h>
#include <jointd/socketcan/host_safety.hpp>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace jointd::socketcan {
namespace {

// The actions CanHost carries out (the rest are the machine's own).
constexpr SafetyActions kShellActions = (1u << 13) - 1;
static_assert(kShellActions == ((kForgetDisarms << 1) - 1));

struct Outcome {
  SafetyStatus next;
  SafetyActions actions = 0;  // the shell's
};

// CanHost's bus flags before the table: on_error and the send and receive results.
SafetyActions reference_bus(SafetyStatus& s, SafetyEvent event) {
  SafetyActions actions = 0;
  switch (event) {
    case SafetyEvent::kBusOff:
      s.bus_off = true;
      break;
    case SafetyEvent::kBusRestarted:
      s.bus_off = false;
      break;
    case SafetyEvent::kNetworkDown:
      s.network_down = true;
      break;
    case SafetyEvent::kNetworkUp:
      s.network_down = false;
      break;
    case SafetyEvent::kErrorPassive:
      if (!s.error_passive) actions |= kLogErrorPassive;
      s.error_passive = true;
      break;
    case SafetyEvent::kErrorWarning:
      if (!s.error_passive) actions |= kLogBusWarning;
      break;
    case SafetyEvent::kBackToActive:
      if (s.error_passive) actions |= kLogBackToActive;
      s.error_passive = false;
      break;
    default:
      break;
  }
  return actions;
}

// CanHost's rules before the table, event by event.
Outcome reference(const SafetyStatus& status, SafetyEvent event, const BoardFindings& findings,
                  const SafetyRules& rules) {
  using enum SafetyState;
  HostMode mode = host_mode(status.state);
  bool arming = status.state == kArming || status.state == kArmingSafe;
  Outcome out{status, 0};
  SafetyStatus& s = out.next;
  const bool bus_wide = s.bus_off || s.network_down;
  const bool fault = findings.any_fault || bus_wide;
  const bool armed_or_recovering = mode == HostMode::kArmed || mode == HostMode::kRecovering;
  const auto enter_safe = [&] {
    if (!arming) out.actions |= kLogFaults | kCountSafeEntry;
    mode = HostMode::kSafe;
    s.clean_exchanges = 0;
    out.actions |= kForgetDisarms;
  };
  switch (event) {
    case SafetyEvent::kCommandsDue: {
      const bool arm = mode == HostMode::kArmed;
      const bool clear = mode == HostMode::kRecovering || (mode == HostMode::kSafe && !bus_wide);
      out.actions = (arm ? kSendArmed : kSendDisarmed) | (clear ? kRequestClear : 0);
      break;
    }
    case SafetyEvent::kFramesDrained:
      if (fault && armed_or_recovering) {
        enter_safe();
        out.actions |= kSendDisarmed | (bus_wide ? 0 : kRequestClear);
      }
      break;
    case SafetyEvent::kExchangeClosed:
      if (armed_or_recovering && fault) {
        enter_safe();
      } else if (mode == HostMode::kRecovering) {
        s.clean_exchanges = findings.all_clean ? s.clean_exchanges + 1 : 0;
        if (s.clean_exchanges >= rules.resync_ticks) {
          const bool rearm = arming || rules.auto_rearm;
          out.actions |= kResyncPositions;
          mode = rearm ? HostMode::kArmed : HostMode::kDisarmed;
          if (!arming)
            out.actions |= kCountRecovery | (rearm ? kLogRecoveredArmed : kLogRecoveredDisarmed);
          arming = false;
        }
      } else if (mode == HostMode::kSafe && !fault) {
        mode = HostMode::kRecovering;
        s.clean_exchanges = 0;
      }
      break;
    case SafetyEvent::kArmRequest:
      if (mode != HostMode::kArmed) {
        mode = HostMode::kRecovering;
        arming = true;
        s.clean_exchanges = 0;
      }
      break;
    case SafetyEvent::kArmGivenUp:  // only arm() gives up, and only while arming
      if (arming) {
        arming = false;
        mode = HostMode::kDisarmed;
      }
      break;
    case SafetyEvent::kDisarmRequest:
      mode = HostMode::kDisarmed;
      arming = false;
      break;
    default:
      out.actions = reference_bus(s, event);
      break;
  }
  if (mode == HostMode::kArmed) arming = false;  // arm() returns as soon as armed
  switch (mode) {
    case HostMode::kDisarmed:
      s.state = kDisarmed;
      break;
    case HostMode::kArmed:
      s.state = kArmed;
      break;
    case HostMode::kSafe:
      s.state = arming ? kArmingSafe : kSafe;
      break;
    case HostMode::kRecovering:
      s.state = arming ? kArming : kRecovering;
      break;
  }
  return out;
}

struct Input {
  SafetyStatus status;
  SafetyEvent event;
  BoardFindings findings;
  SafetyRules rules;
};

std::string describe(const Input& input) {
  std::ostringstream text;
  text << name(input.status.state) << " + " << name(input.event) << " (board fault "
       << input.findings.any_fault << ", all clean " << input.findings.all_clean << ", bus-off "
       << input.status.bus_off << ", network down " << input.status.network_down << ", passive "
       << input.status.error_passive << ", clean " << input.status.clean_exchanges << "/"
       << input.rules.resync_ticks << ", auto_rearm " << input.rules.auto_rearm << ")";
  return text.str();
}

// Every state, event and input the machine can be given.
template <class Visit>
void for_every_input(Visit&& visit) {
  for (std::size_t state = 0; state < kSafetyStateCount; ++state)
    for (std::size_t event = 0; event < kSafetyEventCount; ++event)
      for (unsigned bits = 0; bits < 32; ++bits)
        for (std::uint32_t resync : {1u, 3u})
          for (std::uint32_t clean = 0; clean <= resync + 1; ++clean) {
            Input input;
            input.status = SafetyStatus{static_cast<SafetyState>(state), clean, (bits & 1) != 0,
                                        (bits & 2) != 0, (bits & 4) != 0};
            input.event = static_cast<SafetyEvent>(event);
            input.findings = BoardFindings{(bits & 8) != 0, (bits & 16) != 0};
            for (bool auto_rearm : {true, false}) {
              input.rules = SafetyRules{resync, auto_rearm};
              visit(input);
            }
          }
}

bool row_applies(const SafetyTransition& row, const Input& input) {
  return row.event == input.event && (row.from & in(input.status.state)) != 0 &&
         guard_holds(row.guard, input.status, input.findings, input.rules);
}

TEST(HostSafety, ExactlyOneRowAppliesToEveryStateEventAndInput) {
  std::size_t inputs = 0;
  for_every_input([&](const Input& input) {
    ++inputs;
    int applying = 0;
    for (const SafetyTransition& row : kSafetyTransitions) applying += row_applies(row, input);
    ASSERT_EQ(applying, 1) << describe(input);
  });
  EXPECT_EQ(inputs, kSafetyStateCount * kSafetyEventCount * 32 * (3 + 5) * 2);
}

TEST(HostSafety, EveryStateEventAndInputGivesTheOutcomeOfTheRulesBeforeTheTable) {
  for_every_input([&](const Input& input) {
    const SafetyStep step = safety_step(input.status, input.event, input.findings, input.rules);
    const Outcome expected = reference(input.status, input.event, input.findings, input.rules);
    ASSERT_EQ(name(step.next.state), name(expected.next.state)) << describe(input);
    ASSERT_EQ(step.actions & kShellActions, expected.actions) << describe(input);
    ASSERT_EQ(step.next.bus_off, expected.next.bus_off) << describe(input);
    ASSERT_EQ(step.next.network_down, expected.next.network_down) << describe(input);
    ASSERT_EQ(step.next.error_passive, expected.next.error_passive) << describe(input);
    // The count of clean exchanges matters only where it is kept.
    if (step.next.state == SafetyState::kRecovering || step.next.state == SafetyState::kArming) {
      ASSERT_EQ(step.next.clean_exchanges, expected.next.clean_exchanges) << describe(input);
    }
  });
}

TEST(HostSafety, EveryRowIsReachedAndEveryStateAndEventHasOne) {
  std::vector<int> reached(kSafetyTransitions.size(), 0);
  for_every_input([&](const Input& input) {
    const int row = safety_step(input.status, input.event, input.findings, input.rules).row;
    ASSERT_GE(row, 0) << describe(input);
    ++reached[static_cast<std::size_t>(row)];
  });
  for (std::size_t row = 0; row < reached.size(); ++row)
    EXPECT_GT(reached[row], 0) << "row " << row << " is never reached";
}

TEST(HostSafety, AFaultWhileArmedStopsOnceAndRecoversAfterResyncTicks) {
  HostSafety machine(SafetyRules{3, true});
  machine.on(SafetyEvent::kArmRequest);
  for (int i = 0; i < 3; ++i) machine.on(SafetyEvent::kExchangeClosed, {false, true});
  ASSERT_EQ(machine.mode(), HostMode::kArmed);
  EXPECT_EQ(machine.on(SafetyEvent::kCommandsDue), kSendArmed);
  const SafetyActions stop = machine.on(SafetyEvent::kExchangeClosed, {true, false});
  EXPECT_EQ(stop & kShellActions, kLogFaults | kCountSafeEntry | kForgetDisarms);
  EXPECT_EQ(machine.mode(), HostMode::kSafe);
  EXPECT_EQ(machine.on(SafetyEvent::kExchangeClosed, {true, false}) & kShellActions, 0u);
  EXPECT_EQ(machine.on(SafetyEvent::kCommandsDue), kSendDisarmed | kRequestClear);
  machine.on(SafetyEvent::kExchangeClosed, {false, true});  // the cause is gone
  EXPECT_EQ(machine.mode(), HostMode::kRecovering);
  machine.on(SafetyEvent::kExchangeClosed, {false, true});
  machine.on(SafetyEvent::kExchangeClosed, {false, true});
  EXPECT_EQ(machine.mode(), HostMode::kRecovering);
  const SafetyActions back = machine.on(SafetyEvent::kExchangeClosed, {false, true});
  EXPECT_EQ(back & kShellActions, kResyncPositions | kCountRecovery | kLogRecoveredArmed);
  EXPECT_EQ(machine.mode(), HostMode::kArmed);
}

TEST(HostSafety, BusOffStopsClearRequestsUntilTheBusRestarts) {
  HostSafety machine(SafetyRules{1, true});
  machine.on(SafetyEvent::kArmRequest);
  machine.on(SafetyEvent::kExchangeClosed, {false, true});
  ASSERT_EQ(machine.mode(), HostMode::kArmed);
  machine.on(SafetyEvent::kBusOff);
  const SafetyActions stop = machine.on(SafetyEvent::kFramesDrained, {false, true});
  EXPECT_EQ(stop & (kSendArmed | kSendDisarmed | kRequestClear), kSendDisarmed);
  EXPECT_EQ(machine.on(SafetyEvent::kCommandsDue), kSendDisarmed);
  machine.on(SafetyEvent::kBusRestarted);
  EXPECT_EQ(machine.on(SafetyEvent::kCommandsDue), kSendDisarmed | kRequestClear);
}

// The table as docs/can-protocol.md shows it.
std::string table_markdown() {
  const auto states = [](StateSet set) {
    if (set == kEveryState) return std::string("any");
    std::string text;
    for (std::size_t s = 0; s < kSafetyStateCount; ++s) {
      if (!(set & in(static_cast<SafetyState>(s)))) continue;
      text += (text.empty() ? "" : ", ") + std::string(name(static_cast<SafetyState>(s)));
    }
    return text;
  };
  std::string text = "| in | event | guard | to | actions |\n|---|---|---|---|---|\n";
  for (const SafetyTransition& row : kSafetyTransitions) {
    std::string actions;
    for (std::size_t bit = 0; bit < kSafetyActionCount; ++bit) {
      if (row.actions & (1u << bit))
        actions += (actions.empty() ? "" : ", ") + std::string(action_name(bit));
    }
    text += "| " + states(row.from) + " | " + std::string(name(row.event)) + " | " +
            std::string(name(row.guard)) + " | " +
            (row.to ? std::string(name(*row.to)) : std::string("=")) + " | " + actions + " |\n";
  }
  return text;
}

TEST(HostSafety, TheDocsShowTheTableAsItIs) {
  std::ifstream file(std::filesystem::path(JOINTD_SOURCE_DIR) / "docs/can-protocol.md");
  std::stringstream doc;
  doc << file.rdbuf();
  const std::string text = doc.str();
  const std::string begin = "<!-- host-safety:begin -->\n", end = "<!-- host-safety:end -->";
  const auto from = text.find(begin), to = text.find(end);
  ASSERT_NE(from, std::string::npos) << "no " << begin << "in docs/can-protocol.md";
  ASSERT_NE(to, std::string::npos);
  EXPECT_EQ(text.substr(from + begin.size(), to - from - begin.size()), table_markdown())
      << "docs/can-protocol.md's table, as it should be:\n"
      << table_markdown();
}

}  // namespace
}  // namespace jointd::socketcan
