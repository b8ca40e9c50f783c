// The motion sequencer at 64 ticks a second (exact in binary) over a 0.5 s settle and 1 s crouch
// cycles: the events of a run's start and of each cycle's end, a stop that finishes the current
// cycle and holds the rest posture still, and a start that resumes at phase 0 of a new cycle 0;
// while it waits it holds the posture it is given, still, and a start runs the whole trajectory
// from there.
#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "motion/motion_sequencer.hpp"

namespace jointd::motion {
namespace {

constexpr double kRest = 0.2;
constexpr double kAmplitude = 0.4;
constexpr double kStep = 1.0 / 64;  // s
constexpr int kTicksPerCycle = 64;
constexpr int kSettleTicks = 32;

class SequencerRig {
 public:
  SequencerRig()
      : trajectory_(std::make_unique<RaisedCosineMotion>(std::vector<double>{kRest},
                                                         std::vector<double>{kAmplitude}, 1.0),
                    0.5),
        sequencer(trajectory_, 1) {
    trajectory_.set_start_posture(std::vector<double>{-0.1});
  }
  // The events of trajectory tick `tick`.
  MotionEvents at(int tick, MotionRequest request = MotionRequest::kNone) {
    return sequencer.advance(static_cast<double>(tick) * kStep, request);
  }
  const Setpoints& setpoints() const { return sequencer.setpoints(); }

 private:
  Trajectory trajectory_;

 public:
  MotionSequencer sequencer;
};

bool none(const MotionEvents& e) {
  return !e.cycle_ended && !e.cycle_started && !e.motion_started;
}

TEST(MotionSequencer, SettlesThenStartsTheMotionAndEndsEachCycle) {
  SequencerRig rig;
  for (int t = 0; t < kSettleTicks; ++t) {
    EXPECT_TRUE(none(rig.at(t))) << t;
    EXPECT_FALSE(rig.setpoints().cyclic);
  }
  const MotionEvents start = rig.at(kSettleTicks);
  EXPECT_TRUE(start.motion_started);
  EXPECT_TRUE(start.cycle_started);
  EXPECT_FALSE(start.cycle_ended);
  EXPECT_TRUE(rig.setpoints().cyclic);
  EXPECT_EQ(rig.setpoints().cycle, 0u);
  for (int t = kSettleTicks + 1; t < kSettleTicks + kTicksPerCycle; ++t) {
    EXPECT_TRUE(none(rig.at(t))) << t;
  }
  const MotionEvents next = rig.at(kSettleTicks + kTicksPerCycle);
  EXPECT_TRUE(next.cycle_ended);
  EXPECT_TRUE(next.cycle_started);
  EXPECT_FALSE(next.motion_started);
  EXPECT_EQ(rig.setpoints().cycle, 1u);
}

TEST(MotionSequencer, AStopFinishesTheCurrentCycleThenHoldsTheRestPosture) {
  SequencerRig rig;
  for (int t = 0; t <= kSettleTicks + 15; ++t) rig.at(t);
  EXPECT_TRUE(none(rig.at(kSettleTicks + 16, MotionRequest::kStop)));
  EXPECT_TRUE(rig.setpoints().cyclic) << "the cycle goes on";
  EXPECT_NEAR(rig.setpoints().position[0], kRest + 0.5 * kAmplitude, 1e-9) << "at phase 0.25";
  for (int t = kSettleTicks + 17; t < kSettleTicks + kTicksPerCycle; ++t) {
    EXPECT_TRUE(none(rig.at(t))) << t;
    EXPECT_TRUE(rig.setpoints().cyclic);
  }
  const MotionEvents end = rig.at(kSettleTicks + kTicksPerCycle);
  EXPECT_TRUE(end.cycle_ended);
  EXPECT_FALSE(end.cycle_started) << "no new cycle after a stop";
  EXPECT_FALSE(rig.setpoints().cyclic);
  EXPECT_TRUE(rig.sequencer.held());
  for (int t = kSettleTicks + kTicksPerCycle + 1; t < 4 * kTicksPerCycle; ++t) {
    EXPECT_TRUE(none(rig.at(t, MotionRequest::kStop))) << "a stop while held changes nothing";
    EXPECT_FALSE(rig.setpoints().cyclic);
    EXPECT_EQ(rig.setpoints().phase, 0.0);
    EXPECT_DOUBLE_EQ(rig.setpoints().position[0], kRest);
    EXPECT_EQ(rig.setpoints().velocity[0], 0.0);
  }
}

TEST(MotionSequencer, AStartResumesAtPhaseZeroOfANewCycleZero) {
  SequencerRig rig;
  for (int t = 0; t <= kSettleTicks + 10; ++t) rig.at(t);
  rig.at(kSettleTicks + 11, MotionRequest::kStop);
  int t = kSettleTicks + 12;
  for (; !rig.sequencer.held(); ++t) rig.at(t);
  for (int restart = 0; restart < 2; ++restart) {
    for (const int stop = t + 7; t < stop; ++t) rig.at(t);
    const MotionEvents start = rig.at(t++, MotionRequest::kStart);
    EXPECT_TRUE(start.motion_started);
    EXPECT_TRUE(start.cycle_started);
    EXPECT_FALSE(start.cycle_ended);
    EXPECT_TRUE(rig.setpoints().cyclic);
    EXPECT_EQ(rig.setpoints().cycle, 0u);
    EXPECT_NEAR(rig.setpoints().phase, 0.0, 1e-9);
    EXPECT_NEAR(rig.setpoints().position[0], kRest, 1e-9);
    EXPECT_TRUE(none(rig.at(t++, MotionRequest::kStart)))
        << "a start while running changes nothing";
    for (const int end = t + kTicksPerCycle - 2; t < end; ++t) EXPECT_TRUE(none(rig.at(t)));
    const MotionEvents next = rig.at(t++);
    EXPECT_TRUE(next.cycle_ended);
    EXPECT_TRUE(next.cycle_started);
    EXPECT_EQ(rig.setpoints().cycle, 1u);
    EXPECT_TRUE(none(rig.at(t++, MotionRequest::kStop)));
    for (int ticks = 1; !rig.sequencer.held(); ++t, ++ticks) {
      rig.at(t);
      ASSERT_LE(ticks, kTicksPerCycle) << "the stop ends cycle 1";
    }
  }
}

TEST(MotionSequencer, AStopAskedAsACycleEndsHoldsAtOnce) {
  SequencerRig rig;
  for (int t = 0; t < kSettleTicks + kTicksPerCycle; ++t) rig.at(t);
  const MotionEvents end = rig.at(kSettleTicks + kTicksPerCycle, MotionRequest::kStop);
  EXPECT_TRUE(end.cycle_ended);
  EXPECT_FALSE(end.cycle_started);
  EXPECT_TRUE(rig.sequencer.held());
}

TEST(MotionSequencer, AStopDuringTheSettleEndsTheFirstCycle) {
  SequencerRig rig;
  rig.at(0, MotionRequest::kStop);
  int t = 1;
  for (; !rig.sequencer.held(); ++t) rig.at(t);
  EXPECT_EQ(t, kSettleTicks + kTicksPerCycle + 1);
}

TEST(MotionSequencer, WaitingHoldsTheFollowedPostureAndAStartRunsTheWholeTrajectoryFromIt) {
  SequencerRig rig;
  for (int t = 0; t <= kSettleTicks + 10; ++t) rig.at(t);
  ASSERT_TRUE(rig.setpoints().cyclic);
  rig.sequencer.wait();
  EXPECT_TRUE(rig.sequencer.waiting());
  EXPECT_FALSE(rig.setpoints().cyclic);
  int t = kSettleTicks + 11;
  for (const double where : {0.31, 0.35}) {
    rig.sequencer.follow(0, where);
    EXPECT_TRUE(none(rig.at(t++, MotionRequest::kStop))) << "a stop while waiting changes nothing";
    EXPECT_EQ(rig.setpoints().position[0], where);
    EXPECT_EQ(rig.setpoints().velocity[0], 0.0);
    EXPECT_EQ(rig.setpoints().phase, 0.0);
  }
  const MotionEvents start = rig.at(t++, MotionRequest::kStart);
  EXPECT_FALSE(rig.sequencer.waiting());
  EXPECT_TRUE(none(start)) << "the settle comes first";
  EXPECT_NEAR(rig.setpoints().position[0], 0.35, 1e-9) << "from where it held";
  rig.sequencer.follow(0, 1.0);
  EXPECT_NEAR(rig.setpoints().position[0], 0.35, 1e-9) << "followed only while waiting";
  for (int settle = 1; settle < kSettleTicks; ++settle) EXPECT_TRUE(none(rig.at(t++)));
  const MotionEvents cycle = rig.at(t++);
  EXPECT_TRUE(cycle.motion_started);
  EXPECT_EQ(rig.setpoints().cycle, 0u);
  EXPECT_NEAR(rig.setpoints().position[0], kRest, 1e-9);
}

// A library of two motions at the same 64 ticks a second: the crouch (0), and a gait (1) whose
// velocity at phase 0 is not zero, about another rest posture.
class LibraryRig {
 public:
  LibraryRig() : trajectory_(library(), {"crouch", "gait"}, 0, 0.5), sequencer(trajectory_, 1) {
    trajectory_.set_start_posture(std::vector<double>{kRest});
  }
  MotionEvents at(int tick, MotionRequest request = MotionRequest::kNone,
                  std::size_t motion = kCurrentMotion) {
    return sequencer.advance(static_cast<double>(tick) * kStep, request, motion);
  }
  const Setpoints& setpoints() const { return sequencer.setpoints(); }
  std::size_t current() const { return trajectory_.current(); }

 private:
  static std::vector<std::unique_ptr<CyclicMotion>> library() {
    std::vector<std::unique_ptr<CyclicMotion>> motions;
    motions.push_back(std::make_unique<RaisedCosineMotion>(std::vector<double>{kRest},
                                                           std::vector<double>{kAmplitude}, 1.0));
    motions.push_back(std::make_unique<TwoHarmonicsMotion>(
        std::vector<double>{0.5}, std::vector<TwoHarmonicsMotion::JointWave>{{0.2, 0.05, 0.1}},
        1.0));
    return motions;
  }
  Trajectory trajectory_;

 public:
  MotionSequencer sequencer;
};

// Steps of the commanded position and velocity from one tick to the next: the position moves by
// what its velocity says (the trapezoid rule's error at these accelerations is below 2e-4 rad a
// tick), the velocity by no more than the motions' accelerations allow (below 25 rad/s²).
class StepWatch {
 public:
  void observe(const Setpoints& s, int tick) {
    if (seen_) {
      const double moved = s.position[0] - position_;
      EXPECT_NEAR(moved, 0.5 * (s.velocity[0] + velocity_) * kStep, 2e-4) << "tick " << tick;
      EXPECT_LT(std::abs(s.velocity[0] - velocity_), 25 * kStep) << "tick " << tick;
    }
    seen_ = true;
    position_ = s.position[0];
    velocity_ = s.velocity[0];
  }

 private:
  bool seen_ = false;
  double position_ = 0, velocity_ = 0;
};

TEST(MotionSequencer, ASwitchFinishesTheCycleAndBlendsIntoTheOtherMotionWithoutAStep) {
  LibraryRig rig;
  StepWatch watch;
  int t = 0;
  for (; t < kSettleTicks + 20; ++t) watch.observe((rig.at(t), rig.setpoints()), t);
  // Crouch -> gait mid-cycle: the crouch's cycle goes on to its end.
  EXPECT_FALSE(rig.at(t, MotionRequest::kStart, 1).motion_changed);
  watch.observe(rig.setpoints(), t++);
  for (; t < kSettleTicks + kTicksPerCycle; ++t) {
    EXPECT_TRUE(none(rig.at(t))) << t;
    EXPECT_TRUE(rig.setpoints().cyclic);
    watch.observe(rig.setpoints(), t);
  }
  const MotionEvents switched = rig.at(t);
  watch.observe(rig.setpoints(), t++);
  EXPECT_TRUE(switched.cycle_ended);
  EXPECT_TRUE(switched.motion_changed);
  EXPECT_FALSE(switched.cycle_started) << "the blend comes first: nothing learns";
  EXPECT_EQ(rig.current(), 1u);
  EXPECT_FALSE(rig.setpoints().cyclic);
  for (int blend = 1; blend < kSettleTicks; ++blend, ++t) {
    EXPECT_TRUE(none(rig.at(t))) << t;
    watch.observe(rig.setpoints(), t);
  }
  const MotionEvents gait = rig.at(t);
  watch.observe(rig.setpoints(), t++);
  EXPECT_TRUE(gait.motion_started) << "the supervisor's warm-up applies to the new motion";
  EXPECT_EQ(rig.setpoints().cycle, 0u);
  EXPECT_NEAR(rig.setpoints().position[0], 0.5, 1e-9) << "the gait's rest posture at phase 0";
  // Gait -> crouch: its velocity at the cycle's end carries into the blend.
  rig.at(t, MotionRequest::kStart, 0);
  watch.observe(rig.setpoints(), t++);
  for (int tick = 0; tick < kTicksPerCycle + kSettleTicks + kTicksPerCycle; ++tick, ++t) {
    rig.at(t);
    watch.observe(rig.setpoints(), t);
  }
  EXPECT_EQ(rig.current(), 0u);
  EXPECT_TRUE(rig.setpoints().cyclic);
}

TEST(MotionSequencer, AStartOfAnotherMotionFromTheHeldPostureBlendsIntoItWithoutAStep) {
  LibraryRig rig;
  StepWatch watch;
  int t = 0;
  for (; t < kSettleTicks + 10; ++t) rig.at(t);
  rig.at(t++, MotionRequest::kStop);
  for (; t < kSettleTicks + kTicksPerCycle + 5; ++t) watch.observe((rig.at(t), rig.setpoints()), t);
  ASSERT_TRUE(rig.sequencer.held());
  EXPECT_TRUE(rig.at(t, MotionRequest::kStart, 1).motion_changed);
  watch.observe(rig.setpoints(), t++);
  EXPECT_FALSE(rig.setpoints().cyclic);
  for (int settle = 1; settle < kSettleTicks; ++settle, ++t) {
    watch.observe((rig.at(t), rig.setpoints()), t);
  }
  EXPECT_TRUE(rig.at(t).motion_started);
  watch.observe(rig.setpoints(), t++);
  EXPECT_NEAR(rig.setpoints().position[0], 0.5, 1e-9);
  for (int tick = 0; tick < kTicksPerCycle; ++tick, ++t)
    watch.observe((rig.at(t), rig.setpoints()), t);
}

}  // namespace
}  // namespace jointd::motion
