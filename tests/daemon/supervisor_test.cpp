// The learning supervisor on a stand-in learner that counts what it is asked to do.
#include <gtest/gtest.h>

#include <optional>
#include <vector>

#include "core/learning_supervisor.hpp"
#include "counting_learner.hpp"

namespace jointd::core {
namespace {

using test::CountingLearner;
using test::kDescriptor;

class Supervisor : public ::testing::Test {
 protected:
  Supervisor()
      : instance_(kDescriptor, "knee", 0.02, {}), supervisor_({{&instance_}}, settings()) {}
  static SupervisorSettings settings() {
    SupervisorSettings s;
    s.warmup_cycles = 1;
    s.rms_floor = 0.001;
    return s;
  }
  CountingLearner& learner() { return *static_cast<CountingLearner*>(instance_.handle()); }
  void cycle(double rms) {
    supervisor_.stamp(2.0 * static_cast<double>(cycles_ + 1), 500 * (cycles_ + 1), cycles_);
    ++cycles_;
    supervisor_.cycle_finished(&rms, 1);
  }
  // The events told since the last call.
  std::vector<SupervisorEvent> events() {
    std::vector<SupervisorEvent> out;
    supervisor_.events().drain([&](const SupervisorEvent& e) { out.push_back(e); });
    return out;
  }
  bool frozen() const { return supervisor_.flags(0) == JOINTD_SIGNAL_LEARNING_FROZEN; }
  // From a start: a best of 0.02, then three divergences, each rolled back, each trial finding the
  // best table fine — the learner's fault every time.
  void diverge_three_times() {
    supervisor_.motion_started();
    cycle(0.05);
    cycle(0.02);
    for (int rollback = 1; rollback <= 3; ++rollback) {
      cycle(0.03);
      cycle(0.03);
      EXPECT_EQ(learner().rollbacks, rollback);
      cycle(0.0201);
    }
  }

  ControllerInstance instance_;
  LearningSupervisor supervisor_;
  std::uint64_t cycles_ = 0;
};

using Kind = SupervisorEventKind;

TEST_F(Supervisor, TellsEveryDecisionWithItsFigures) {
  diverge_three_times();
  const std::vector<SupervisorEvent> told = events();
  ASSERT_EQ(told.size(), 5u);
  EXPECT_EQ(told[0].kind, Kind::kWarmupEnded);
  EXPECT_EQ(told[0].joint, kAllJoints);
  EXPECT_EQ(told[0].cycle, 0u);
  EXPECT_EQ(told[0].count, 1u);
  for (std::uint32_t r = 0; r < 3; ++r) {
    const SupervisorEvent& rollback = told[1 + r];
    EXPECT_EQ(rollback.kind, Kind::kRolledBack);
    EXPECT_EQ(rollback.joint, 0u);
    EXPECT_EQ(rollback.cycle, 3 + 3 * r) << "the second rise's cycle";
    EXPECT_EQ(rollback.time, 2.0 * (4 + 3 * r));
    EXPECT_EQ(rollback.tick, 500 * (4 + 3 * r));
    EXPECT_EQ(rollback.count, r + 1);
    EXPECT_EQ(rollback.value, 0.03);
    EXPECT_EQ(rollback.reference, 0.02);
  }
  EXPECT_EQ(told[4].kind, Kind::kFrozen);
  EXPECT_EQ(told[4].count, 3u);
  EXPECT_EQ(told[4].value, 0.0201);
  EXPECT_EQ(told[4].reference, 0.02);

  cycle(0.04);  // a payload: the frozen best table no longer holds the error
  cycle(0.041);
  const std::vector<SupervisorEvent> relearn = events();
  ASSERT_EQ(relearn.size(), 1u);
  EXPECT_EQ(relearn[0].kind, Kind::kRelearning);
  EXPECT_EQ(relearn[0].count, 2u);
  EXPECT_EQ(relearn[0].value, 0.041);
  EXPECT_EQ(relearn[0].reference, 0.02);
  EXPECT_STREQ(kind_name(relearn[0].kind), "relearning");
}

TEST_F(Supervisor, TellsARebaselineWithTheOldAndTheNewBest) {
  supervisor_.motion_started();
  cycle(0.05);
  cycle(0.02);
  cycle(0.04);
  cycle(0.039);
  cycle(0.041);  // the restored best table does no better: the plant has changed
  const std::vector<SupervisorEvent> told = events();
  ASSERT_EQ(told.size(), 3u);
  EXPECT_EQ(told[1].kind, Kind::kRolledBack);
  EXPECT_EQ(told[2].kind, Kind::kRebaselined);
  EXPECT_EQ(told[2].value, 0.041);
  EXPECT_EQ(told[2].reference, 0.02);
}

TEST_F(Supervisor, TellsAGuardTripOnceAndItsResume) {
  supervisor_.motion_started();
  cycle(0.05);
  (void)events();
  supervisor_.stamp(3.0, 750, 1);
  EXPECT_TRUE(supervisor_.guard(0, -0.5, 0.0));
  EXPECT_TRUE(supervisor_.guard(0, 0.6, 0.0));  // still tripped: no second event
  cycle(0.2);
  cycle(0.3);  // a whole clean cycle
  supervisor_.stamp(9.0, 2250, 4);
  EXPECT_TRUE(supervisor_.guard(0, 0.0, 0.3));  // the body tilts past 15 degrees
  const std::vector<SupervisorEvent> told = events();
  ASSERT_EQ(told.size(), 3u);
  EXPECT_EQ(told[0].kind, Kind::kGuardTrippedError);
  EXPECT_EQ(told[0].time, 3.0);
  EXPECT_EQ(told[0].tick, 750u);
  EXPECT_EQ(told[0].value, 0.5);
  EXPECT_EQ(told[0].reference, SupervisorSettings{}.max_error);
  EXPECT_EQ(told[1].kind, Kind::kGuardResumed);
  EXPECT_EQ(told[1].value, 0.3);
  EXPECT_EQ(told[2].kind, Kind::kGuardTrippedTilt);
  EXPECT_EQ(told[2].cycle, 4u);
  EXPECT_EQ(told[2].value, 0.3);
  EXPECT_EQ(told[2].reference, SupervisorSettings{}.max_tilt);
}

TEST_F(Supervisor, NoLearningInTheFirstCycleAfterAStart) {
  supervisor_.motion_started();
  EXPECT_TRUE(frozen());
  cycle(0.05);
  EXPECT_FALSE(frozen());
  EXPECT_EQ(learner().checkpoints, 0);  // the warm-up cycle's table is not a candidate
}

TEST_F(Supervisor, CheckpointsEveryNewBestAndRollsBackAfterTwoRises) {
  supervisor_.motion_started();
  cycle(0.05);  // warm-up
  cycle(0.04);
  cycle(0.03);
  EXPECT_EQ(learner().checkpoints, 2);
  cycle(0.0305);  // within 5 % of the best: not a rise
  cycle(0.034);   // a rise
  EXPECT_EQ(learner().rollbacks, 0);
  cycle(0.036);  // the second rise in a row: back to the best table
  EXPECT_EQ(learner().rollbacks, 1);
  EXPECT_EQ(supervisor_.counters().rollbacks, 1u);
  EXPECT_TRUE(frozen()) << "the restored table is tried for a cycle without learning";
  cycle(0.0301);  // the trial: the best table is as good as before, the learner had diverged
  EXPECT_FALSE(frozen());
  EXPECT_EQ(supervisor_.counters().rebaselines, 0u);
  EXPECT_EQ(learner().checkpoints, 2);
}

TEST_F(Supervisor, FreezesAfterRepeatedRollbacksWithoutANewBest) {
  diverge_three_times();
  EXPECT_TRUE(frozen());
  for (int i = 0; i < 4; ++i) cycle(0.0201);
  EXPECT_TRUE(frozen()) << "a diverged joint stays frozen while its best table holds";
  supervisor_.motion_started();  // a new motion unfreezes
  cycle(0.03);
  EXPECT_FALSE(frozen());
}

TEST_F(Supervisor, AFrozenJointLearnsAgainWhenALoadRaisesItsError) {
  diverge_three_times();
  ASSERT_TRUE(frozen());
  cycle(0.04);  // a payload: the frozen best table no longer holds the error
  EXPECT_TRUE(frozen());
  cycle(0.041);
  EXPECT_FALSE(frozen()) << "the plant changed: learning resumes from the new level";
  EXPECT_EQ(supervisor_.counters().rebaselines, 1u);
  EXPECT_EQ(learner().rollbacks, 3);
}

TEST_F(Supervisor, ALoadThatTheBestTableCannotUndoBecomesTheNewBest) {
  supervisor_.motion_started();
  cycle(0.05);
  cycle(0.02);
  cycle(0.02);
  cycle(0.04);  // a payload: the error jumps
  cycle(0.039);
  EXPECT_EQ(learner().rollbacks, 1);
  cycle(0.041);  // the restored best table does no better: the plant has changed
  EXPECT_EQ(supervisor_.counters().rebaselines, 1u);
  EXPECT_FALSE(frozen()) << "learning goes on from the new level";
  EXPECT_EQ(learner().checkpoints, 2);  // the restored table is the new level's best
  cycle(0.03);
  cycle(0.025);
  EXPECT_EQ(learner().checkpoints, 4);
  EXPECT_EQ(learner().rollbacks, 1);
}

TEST_F(Supervisor, RisesBelowTheFloorAreNoise) {
  supervisor_.motion_started();
  cycle(0.01);
  cycle(0.0002);
  for (int i = 0; i < 5; ++i) cycle(0.0008);
  EXPECT_EQ(learner().rollbacks, 0);
}

TEST_F(Supervisor, GuardZeroesAndFreezesAtOnceAndReleasesAfterACleanCycle) {
  supervisor_.motion_started();
  cycle(0.05);
  EXPECT_FALSE(supervisor_.guard(0, 0.01, 0.0));
  EXPECT_TRUE(supervisor_.guard(0, 0.5, 0.0));  // |error| beyond 10 degrees
  EXPECT_TRUE(frozen());
  EXPECT_TRUE(supervisor_.guard(0, 0.01, 0.0));  // stays off for the rest of the cycle
  cycle(0.2);                                    // the cycle in which it tripped
  EXPECT_TRUE(frozen());
  cycle(0.3);  // a whole clean cycle, the correction still zeroed
  EXPECT_FALSE(frozen());
  EXPECT_EQ(learner().rollbacks, 0) << "cycles run without the correction judge no table";
  EXPECT_TRUE(supervisor_.guard(0, 0.0, 0.5));  // the body tilts past 15 degrees
  EXPECT_EQ(supervisor_.counters().guard_trips, 2u);
}

TEST_F(Supervisor, LearningSwitchesOffPerJoint) {
  supervisor_.motion_started();
  cycle(0.05);
  supervisor_.set_enabled(0, false);
  EXPECT_TRUE(frozen());
  cycle(0.01);
  EXPECT_EQ(learner().checkpoints, 0);
  supervisor_.set_enabled(0, true);
  EXPECT_FALSE(frozen());
}

std::uint32_t slowdown_bits(std::uint32_t flags) {
  return (flags & JOINTD_SIGNAL_SLOWDOWN_MASK) >> JOINTD_SIGNAL_SLOWDOWN_SHIFT;
}

TEST_F(Supervisor, NeverSlowsALearnerUnlessAskedTo) {
  supervisor_.motion_started();
  cycle(0.05);
  cycle(0.02);
  cycle(0.03);  // a rise
  supervisor_.slow_down_all(0.01, 0.02);
  EXPECT_EQ(slowdown_bits(supervisor_.flags(0)), 0u);
  EXPECT_EQ(supervisor_.counters().slowdowns, 0u);
}

// One knee's learner under a supervisor that slows it (max_slowdown 2, restore_cycles 2), with
// the slow-down's opt-in triggers (a rise, a shrinking margin) or without them, as configured.
class SupervisorSlowdown : public ::testing::Test {
 protected:
  void start(bool on_rise_and_shrink) {
    SupervisorSettings s;
    s.rms_floor = 0.001;
    s.max_slowdown = 2;
    s.restore_cycles = 2;
    s.slow_on_rise = s.slow_on_shrink = on_rise_and_shrink;
    supervisor.emplace(std::vector<std::vector<ControllerInstance*>>{{&instance}}, s);
    supervisor->motion_started();
  }
  void cycle(double rms) {
    supervisor->stamp(2.0 * static_cast<double>(n + 1), 500 * (n + 1), n);
    ++n;
    supervisor->cycle_finished(&rms, 1);
  }
  std::uint32_t slowdown() const { return slowdown_bits(supervisor->flags(0)); }
  std::vector<Kind> kinds() {
    std::vector<Kind> out;
    supervisor->events().drain([&](const SupervisorEvent& e) { out.push_back(e.kind); });
    return out;
  }

  ControllerInstance instance{kDescriptor, "knee", 0.02, {}};
  CountingLearner& learner = *static_cast<CountingLearner*>(instance.handle());
  std::optional<LearningSupervisor> supervisor;
  std::uint64_t n = 0;
};

TEST_F(SupervisorSlowdown, ARiseHalvesTheRateAndCalmCyclesRestoreIt) {
  start(true);
  cycle(0.05);  // warm-up
  cycle(0.02);  // the best
  cycle(0.03);  // a rise: half the rate, before any roll-back
  EXPECT_EQ(slowdown(), 1u);
  EXPECT_EQ(learner.rollbacks, 0);
  supervisor->slow_down_all(0.01, 0.02);  // a shrinking margin: half again
  EXPECT_EQ(slowdown(), 2u);
  supervisor->slow_down_all(0.01, 0.02);
  EXPECT_EQ(slowdown(), 2u) << "at most max_slowdown halvings";
  cycle(0.019);
  EXPECT_EQ(slowdown(), 2u);
  cycle(0.018);  // two calm cycles: one halving back
  EXPECT_EQ(slowdown(), 1u);
  cycle(0.017);
  cycle(0.016);
  EXPECT_EQ(slowdown(), 0u);
  EXPECT_EQ(supervisor->counters().slowdowns, 2u) << "the capped halving is not one";
  EXPECT_EQ(kinds(), (std::vector<Kind>{Kind::kWarmupEnded, Kind::kSlowedDown, Kind::kBalanceSlowed,
                                        Kind::kSpedUp, Kind::kSpedUp}));
  supervisor->motion_started();
  EXPECT_EQ(slowdown(), 0u) << "a restart learns at the full rate";
}

// As the project's configs have it: only a balance hold slows (to the slowest), and a rise or a
// shrink, not calm, delays the rate's return.
TEST_F(SupervisorSlowdown, WithoutItsTriggersOnlyAHoldSlowsAndARiseOrShrinkIsNotCalm) {
  start(false);
  cycle(0.05);  // warm-up: the start's tables are kept
  EXPECT_EQ(learner.checkpoints, 1);
  cycle(0.02);  // the best
  cycle(0.03);  // a rise
  supervisor->slow_down_all(0.01, 0.02);
  EXPECT_EQ(slowdown(), 0u) << "neither a rise nor a shrink short of a hold slows";
  supervisor->hold_for_balance(0.01, 0.02, 1);
  EXPECT_EQ(learner.rollbacks, 1);
  EXPECT_EQ(supervisor->flags(0), JOINTD_SIGNAL_LEARNING_FROZEN);
  cycle(0.02);  // held: not judged
  supervisor->release_balance_hold(0.03, 2);
  EXPECT_EQ(slowdown(), 2u) << "released at the slowest";
  cycle(0.02);
  cycle(0.03);  // a rise: the calm count starts again
  cycle(0.02);
  supervisor->slow_down_all(0.01, 0.02);  // a shrink: so does it, without slowing
  cycle(0.02);
  EXPECT_EQ(slowdown(), 2u);
  cycle(0.02);  // two calm cycles in a row
  EXPECT_EQ(slowdown(), 1u);
  EXPECT_EQ(supervisor->counters().slowdowns, 2u);
  EXPECT_EQ(kinds(), (std::vector<Kind>{Kind::kWarmupEnded, Kind::kBalanceHeld,
                                        Kind::kBalanceReleased, Kind::kSpedUp}));
}

}  // namespace
}  // namespace jointd::core
