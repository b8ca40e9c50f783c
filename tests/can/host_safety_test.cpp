// The host's safety state machine, exhaustively: for every state, event and input (the boards'
// findings, the bus's condition, the clean exchanges so far, the re-arms in the window, the rules)
// exactly one row of the table applies, and its outcome is the one the rules written out as plain
// code give (the reference below). Every row is reached by some input, docs/can-protocol.md shows
// the table as it is, and a few runs of events show the policy: re-arm, latch, bus back.
#include <gtest/gtest.h>
#include <jointd/socketcan/host_safety.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace jointd::socketcan {
namespace {

// The rules of the machine written out as plain code, independently of the table: a fault on a
// live robot stops it (or latches it with the re-arm budget spent), arming starts over on a fault,
// recovery re-arms after resync_ticks clean exchanges, the bus is back on a restart frame or an
// answer.
struct Outcome {
  SafetyStatus next;
  SafetyActions actions = 0;  // the shell's
};

// Re-arms in the window, counted from the ring.
std::uint32_t recent_rearms(const SafetyStatus& s, const SafetyRules& rules) {
  std::uint32_t recent = 0;
  for (std::uint32_t i = 0; i < std::min(s.rearms, kMaxRearmsLimit); ++i) {
    const std::uint64_t at = s.rearm_at[(s.rearms - 1 - i) % kMaxRearmsLimit];
    if (s.exchange - at < rules.rearm_window_exchanges) ++recent;
  }
  return recent;
}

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
    case SafetyEvent::kBusAnswered:
      s.bus_off = false;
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

Outcome reference(const SafetyStatus& status, SafetyEvent event, const BoardFindings& findings,
                  const SafetyRules& rules) {
  using enum SafetyState;
  Outcome out{status, 0};
  SafetyStatus& s = out.next;
  if (event == SafetyEvent::kCommandsDue) ++s.exchange;
  const bool bus_down = s.bus_off || s.network_down;
  const bool fault = findings.any_fault || bus_down;
  const bool live = s.state == kArmed || s.state == kRecovering;
  const bool budget = recent_rearms(s, rules) < rules.max_rearms;
  const auto stop = [&] {
    out.actions |= kLogFaults | kCountSafeEntry | kForgetDisarms;
    s.clean_exchanges = 0;
    s.state = budget ? kSafe : kLatched;
    if (!budget) out.actions |= kLogLatched | kCountLatch;
  };
  const auto arming_fault = [&] {
    out.actions |= kForgetDisarms | kCountArmingFault;
    s.clean_exchanges = 0;
    s.state = kArmingSafe;
  };
  switch (event) {
    case SafetyEvent::kCommandsDue: {
      const bool clear = s.state == kRecovering || s.state == kArming ||
                         ((s.state == kSafe || s.state == kArmingSafe) && !bus_down);
      out.actions = (s.state == kArmed ? kSendArmed : kSendDisarmed) | (clear ? kRequestClear : 0);
      break;
    }
    case SafetyEvent::kFramesDrained:
      if (fault && (live || s.state == kArming)) {
        live ? stop() : arming_fault();
        const bool clear = !bus_down && s.state != kLatched;
        out.actions |= kSendDisarmed | (clear ? kRequestClear : 0);
      }
      break;
    case SafetyEvent::kExchangeClosed:
      if (fault && live) {
        stop();
      } else if (fault && s.state == kArming) {
        arming_fault();
      } else if (!fault && (s.state == kRecovering || s.state == kArming)) {
        s.clean_exchanges = findings.all_clean ? s.clean_exchanges + 1 : 0;
        if (s.clean_exchanges >= rules.resync_ticks) {
          out.actions |= kResyncPositions;
          if (s.state == kRecovering) {
            out.actions |= kCountRecovery | kLogRecovered;
            s.rearm_at[s.rearms % kMaxRearmsLimit] = s.exchange;
            ++s.rearms;
          }
          s.state = kArmed;
        }
      } else if (!fault && (s.state == kSafe || s.state == kArmingSafe)) {
        s.state = s.state == kSafe ? kRecovering : kArming;
        s.clean_exchanges = 0;
      }
      break;
    case SafetyEvent::kArmRequest:
      if (s.state != kArmed) {
        s.state = kArming;
        s.clean_exchanges = 0;
        s.rearms = 0;
      }
      break;
    case SafetyEvent::kArmGivenUp:
      if (s.state == kArming || s.state == kArmingSafe) s.state = kDisarmed;
      break;
    case SafetyEvent::kDisarmRequest:
      if (s.state != kLatched) s.state = kDisarmed;  // only arming clears a latch
      break;
    default:
      out.actions = reference_bus(s, event);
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
       << input.rules.resync_ticks << ", re-arms " << input.status.rearms << " (window "
       << recent_rearms(input.status, input.rules) << " of " << input.rules.max_rearms << "))";
  return text.str();
}

// Re-arm histories: none, one recent, two recent, two gone from the window.
constexpr std::uint64_t kNow = 1000, kWindow = 100;
constexpr std::size_t kHistories = 4;
void set_history(SafetyStatus& status, std::size_t history) {
  status.exchange = kNow;
  const std::uint64_t recent[] = {kNow - 10, kNow - 5}, old[] = {kNow - 200, kNow - 150};
  status.rearms = history == 0 ? 0 : history == 1 ? 1 : 2;
  for (std::uint32_t i = 0; i < status.rearms; ++i)
    status.rearm_at[i] = history == 3 ? old[i] : recent[i + (history == 1 ? 1 : 0)];
}

// Every state, event and input the machine can be given.
template <class Visit>
void for_every_input(Visit&& visit) {
  for (std::size_t state = 0; state < kSafetyStateCount; ++state)
    for (std::size_t event = 0; event < kSafetyEventCount; ++event)
      for (unsigned bits = 0; bits < 32; ++bits)
        for (std::uint32_t resync : {1u, 3u})
          for (std::uint32_t clean = 0; clean <= resync + 1; ++clean)
            for (std::size_t history = 0; history < kHistories; ++history) {
              Input input;
              input.status.state = static_cast<SafetyState>(state);
              input.status.clean_exchanges = clean;
              input.status.bus_off = (bits & 1) != 0;
              input.status.network_down = (bits & 2) != 0;
              input.status.error_passive = (bits & 4) != 0;
              set_history(input.status, history);
              input.event = static_cast<SafetyEvent>(event);
              input.findings = BoardFindings{(bits & 8) != 0, (bits & 16) != 0};
              for (std::uint32_t max_rearms : {0u, 2u}) {
                input.rules = SafetyRules{resync, max_rearms, kWindow};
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
  EXPECT_EQ(inputs, kSafetyStateCount * kSafetyEventCount * 32 * (3 + 5) * kHistories * 2);
}

TEST(HostSafety, EveryStateEventAndInputGivesTheOutcomeOfTheRulesWrittenOut) {
  for_every_input([&](const Input& input) {
    const SafetyStep step = safety_step(input.status, input.event, input.findings, input.rules);
    const Outcome expected = reference(input.status, input.event, input.findings, input.rules);
    ASSERT_EQ(name(step.next.state), name(expected.next.state)) << describe(input);
    ASSERT_EQ(step.actions & kShellActions, expected.actions) << describe(input);
    ASSERT_EQ(step.next.bus_off, expected.next.bus_off) << describe(input);
    ASSERT_EQ(step.next.network_down, expected.next.network_down) << describe(input);
    ASSERT_EQ(step.next.error_passive, expected.next.error_passive) << describe(input);
    ASSERT_EQ(step.next.exchange, expected.next.exchange) << describe(input);
    ASSERT_EQ(step.next.rearms, expected.next.rearms) << describe(input);
    ASSERT_EQ(recent_rearms(step.next, input.rules), recent_rearms(expected.next, input.rules))
        << describe(input);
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

// Runs the machine through whole exchanges.
class Machine {
 public:
  explicit Machine(const SafetyRules& rules) : machine_(rules) {}
  // One exchange with these findings at its close; the actions of all its steps.
  SafetyActions exchange(const BoardFindings& findings = {false, true}) {
    SafetyActions actions = machine_.on(SafetyEvent::kCommandsDue);
    actions |= machine_.on(SafetyEvent::kFramesDrained, {false, true});
    return actions | machine_.on(SafetyEvent::kExchangeClosed, findings);
  }
  void arm() {
    machine_.on(SafetyEvent::kArmRequest);
    for (int i = 0; i < 100 && machine_.status().state != SafetyState::kArmed; ++i) exchange();
  }
  // A fault of one exchange, then clean ones until armed again (or `limit` exchanges).
  SafetyActions fault_and_recover(int limit = 20) {
    SafetyActions actions = exchange({true, false});
    for (int i = 0; i < limit && machine_.status().state != SafetyState::kArmed; ++i)
      actions |= exchange();
    return actions;
  }
  HostSafety* operator->() { return &machine_; }
  SafetyState state() const { return machine_.status().state; }
  HostSafety machine_;
};

TEST(HostSafety, AFaultWhileArmedStopsOnceAndRecoversAfterResyncTicks) {
  HostSafety machine(SafetyRules{3, 3, 15000});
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
  EXPECT_EQ(back & kShellActions, kResyncPositions | kCountRecovery | kLogRecovered);
  EXPECT_EQ(machine.mode(), HostMode::kArmed);
}

TEST(HostSafety, TheFaultAfterMaxRearmsInTheWindowLatchesUntilAnOperatorArms) {
  Machine m(SafetyRules{1, 2, 1000});
  m.arm();
  EXPECT_EQ(m.fault_and_recover() & kLogRecovered, kLogRecovered);
  EXPECT_EQ(m.fault_and_recover() & kLogRecovered, kLogRecovered);
  ASSERT_EQ(m.state(), SafetyState::kArmed);
  const SafetyActions third = m.fault_and_recover(500);
  EXPECT_EQ(third & (kLogLatched | kCountLatch | kCountSafeEntry | kLogRecovered),
            kLogLatched | kCountLatch | kCountSafeEntry);
  EXPECT_EQ(m.state(), SafetyState::kLatched) << "clean exchanges do not re-arm a latch";
  EXPECT_EQ(m.exchange() & (kSendArmed | kSendDisarmed | kRequestClear), kSendDisarmed)
      << "latched boards keep their faults for the operator to read";
  m->on(SafetyEvent::kDisarmRequest);
  EXPECT_EQ(m.state(), SafetyState::kLatched) << "a disarm keeps the latch";
  m.arm();  // the operator
  EXPECT_EQ(m.state(), SafetyState::kArmed);
  EXPECT_EQ(m.fault_and_recover() & kLogRecovered, kLogRecovered) << "arming gave a fresh budget";
}

TEST(HostSafety, TheRearmWindowSlides) {
  Machine m(SafetyRules{1, 1, 50});
  m.arm();
  m.fault_and_recover();
  ASSERT_EQ(m.state(), SafetyState::kArmed);
  for (int i = 0; i < 45; ++i) m.exchange();  // the re-arm still within 50 exchanges
  m.exchange({true, false});
  EXPECT_EQ(m.state(), SafetyState::kLatched);

  Machine later(SafetyRules{1, 1, 50});
  later.arm();
  later.fault_and_recover();
  for (int i = 0; i < 50; ++i) later.exchange();  // the re-arm has left the window
  later.fault_and_recover();
  EXPECT_EQ(later.state(), SafetyState::kArmed);
}

TEST(HostSafety, MaxRearmsZeroLatchesEveryFault) {
  Machine m(SafetyRules{1, 0, 1000});
  m.arm();
  m.exchange({true, false});
  EXPECT_EQ(m.state(), SafetyState::kLatched);
}

TEST(HostSafety, AFaultWhileArmingIsCounted) {
  Machine m(SafetyRules{3, 3, 1000});
  m->on(SafetyEvent::kArmRequest);
  const SafetyActions actions = m.exchange({true, false});
  EXPECT_EQ(actions & (kCountArmingFault | kLogFaults | kCountSafeEntry), kCountArmingFault);
  EXPECT_EQ(m.state(), SafetyState::kArmingSafe);
}

TEST(HostSafety, BusOffStopsClearRequestsUntilTheBusRestartsOrABoardAnswers) {
  for (SafetyEvent back : {SafetyEvent::kBusRestarted, SafetyEvent::kBusAnswered}) {
    HostSafety machine(SafetyRules{1, 3, 1000});
    machine.on(SafetyEvent::kArmRequest);
    machine.on(SafetyEvent::kExchangeClosed, {false, true});
    ASSERT_EQ(machine.mode(), HostMode::kArmed);
    machine.on(SafetyEvent::kBusOff);
    const SafetyActions stop = machine.on(SafetyEvent::kFramesDrained, {false, true});
    EXPECT_EQ(stop & (kSendArmed | kSendDisarmed | kRequestClear), kSendDisarmed);
    EXPECT_EQ(machine.on(SafetyEvent::kCommandsDue), kSendDisarmed);
    machine.on(back);
    EXPECT_EQ(machine.on(SafetyEvent::kCommandsDue), kSendDisarmed | kRequestClear) << name(back);
  }
}

TEST(HostSafety, TheInterfaceIsBackOnlyWhenABoardAnswers) {
  HostSafety machine(SafetyRules{1, 3, 1000});
  machine.on(SafetyEvent::kNetworkDown);
  machine.on(SafetyEvent::kBusRestarted);  // a restart frame is about bus-off, not the link
  EXPECT_TRUE(machine.bus_down());
  machine.on(SafetyEvent::kBusAnswered);
  EXPECT_FALSE(machine.bus_down());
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
