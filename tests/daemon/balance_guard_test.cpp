// The balance guard over the learning supervisor, on a stand-in learner that counts its
// roll-backs: which margin trends hold the learners, which do not, and the release.
#include <gtest/gtest.h>

#include <initializer_list>
#include <vector>

#include "core/balance_guard.hpp"
#include "counting_learner.hpp"

namespace jointd::core {
namespace {

using test::CountingLearner;
using test::kDescriptor;

constexpr double kMm = 0.001;
constexpr double kTick = 0.02;

class Guard : public ::testing::Test {
 protected:
  Guard()
      : instance_(kDescriptor, "ankle", kTick, {}),
        supervisor_({{&instance_}}, SupervisorSettings{}),
        guard_(supervisor_, BalanceGuardSettings{}, 1) {
    supervisor_.motion_started();
    guard_.motion_started();
  }
  CountingLearner& learner() { return *static_cast<CountingLearner*>(instance_.handle()); }
  bool frozen() const { return supervisor_.flags(0) == JOINTD_SIGNAL_LEARNING_FROZEN; }
  // One cycle whose smallest margin is `margin_mm`, reached at its last ticks.
  void cycle(double margin_mm) { cycle_through({60, 50, margin_mm}); }
  // A cycle through these margins, one trajectory tick each.
  void cycle_through(std::initializer_list<double> margins_mm) {
    double smallest = 1e9;
    for (double m : margins_mm) {
      tick(m);
      smallest = std::min(smallest, m);
    }
    CycleBalance b;
    b.measured_s = kTick * static_cast<double>(margins_mm.size());
    b.min_margin = b.stance_min_margin = smallest * kMm;  // not a gait: every tick is stance
    guard_.cycle_finished(b);
    const double rms = 0.01;
    supervisor_.cycle_finished(&rms, 1);
  }
  void tick(double margin_mm) {
    balance::BalanceSample s;
    s.valid = true;
    s.margin = margin_mm * kMm;
    guard_.tick(s, kTick);
  }
  BalanceGuardCounters counters() const { return guard_.counters(); }

  ControllerInstance instance_;
  LearningSupervisor supervisor_;
  BalanceGuard guard_;
};

TEST_F(Guard, SteadyOrSteppedMarginsNeverHold) {
  for (int c = 0; c < 5; ++c) cycle(40);
  cycle(25);  // a load: the plant changed once, the margin stays where it went
  for (int c = 0; c < 5; ++c) cycle(25.5 - 0.1 * c);
  EXPECT_EQ(counters().trend_holds + counters().fall_holds, 0u);
  EXPECT_FALSE(frozen());
}

TEST_F(Guard, ShrinkingCyclesHoldTheLearnersOnTheirBestTable) {
  cycle(40);  // warm-up
  cycle(40);  // the supervisor's first best: a checkpoint
  ASSERT_EQ(learner().checkpoints, 1);
  cycle(36);  // a shrink, but within 20 % of the reference
  EXPECT_FALSE(frozen());
  cycle(31);  // the second shrink in a row, now 22 % below: hold
  EXPECT_EQ(counters().trend_holds, 1u);
  EXPECT_EQ(learner().rollbacks, 1);
  EXPECT_TRUE(frozen());
  EXPECT_TRUE(supervisor_.frozen(0));
  cycle(39);
  EXPECT_TRUE(frozen()) << "one clean cycle is not enough";
  cycle(39);
  EXPECT_FALSE(frozen());
  EXPECT_EQ(counters().releases, 1u);
  EXPECT_EQ(learner().checkpoints, 1) << "the held cycles were not judged";

  // Both decisions are told, with their margins: the hold at 31 mm below 80 % of the 40 mm
  // reference, the release after two clean cycles at 39 mm.
  std::vector<SupervisorEvent> balance;
  supervisor_.events().drain([&](const SupervisorEvent& event) {
    if (is_balance_event(event.kind)) balance.push_back(event);
  });
  ASSERT_EQ(balance.size(), 2u);
  EXPECT_EQ(balance[0].kind, SupervisorEventKind::kBalanceHeld);
  EXPECT_NEAR(balance[0].value, 31 * kMm, 1e-12);
  EXPECT_NEAR(balance[0].reference, 32 * kMm, 1e-12);
  EXPECT_EQ(balance[0].count, 1u);
  EXPECT_EQ(balance[1].kind, SupervisorEventKind::kBalanceReleased);
  EXPECT_NEAR(balance[1].value, 39 * kMm, 1e-12);
  EXPECT_EQ(balance[1].count, 2u);
}

TEST_F(Guard, AFallWithinACycleHoldsAtOnce) {
  cycle(40);
  cycle(40);
  tick(45);
  tick(38);
  tick(30);
  tick(22);
  EXPECT_FALSE(frozen()) << "still more than 20 mm from the edge";
  tick(14);  // 8 mm a tick = 0.4 m/s: the edge in 0.035 s
  EXPECT_EQ(counters().fall_holds, 1u);
  EXPECT_TRUE(frozen());
  EXPECT_EQ(learner().rollbacks, 1);
}

TEST_F(Guard, ALoadThatLeavesMarginIsLeftToTheSupervisor) {
  for (int c = 0; c < 5; ++c) cycle(57);
  cycle_through({60, 50, 40, 29, 29});  // the 5 kg load: half the margin gone within a cycle
  for (int c = 0; c < 5; ++c) cycle(60);
  EXPECT_EQ(counters().trend_holds + counters().fall_holds, 0u);
}

TEST_F(Guard, IdleWhereEveryCycleTouchesTheEdge) {
  // Stepping: the stance foot rolls onto its toes every cycle.
  for (int c = 0; c < 3; ++c) cycle_through({60, 40, 20, 5, 0, -1, 40});
  EXPECT_EQ(counters().trend_holds + counters().fall_holds, 0u);
}

TEST_F(Guard, AChangeOfSupportIsNotAFall) {
  cycle(40);
  cycle(40);
  // Stepping: the margin jumps down as a foot lifts, then recovers.
  cycle_through({60, 58, 20, 24, 30, 60});
  EXPECT_EQ(counters().fall_holds, 0u);
}

TEST_F(Guard, TheWarmUpCycleNeverHolds) {
  cycle_through({40, 30, 20, 10, 5});
  EXPECT_EQ(counters().fall_holds, 0u);
}

TEST_F(Guard, TheSecondHoldIsNeverReleased) {
  cycle(40);
  cycle(40);
  for (int hold = 1; hold <= 2; ++hold) {
    cycle(36);
    cycle(31);
    EXPECT_EQ(counters().trend_holds, static_cast<std::uint64_t>(hold));
    cycle(40);
    cycle(40);
  }
  EXPECT_EQ(counters().releases, 1u);
  for (int c = 0; c < 5; ++c) cycle(40);
  EXPECT_TRUE(frozen());
}

}  // namespace
}  // namespace jointd::core
