// The FAM's fuzzy arithmetic and learning rules (paper section 3), tested on the core library.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "fam.hpp"

namespace jointd::fam {
namespace {

constexpr std::uint32_t kPhaseSets = 36;
constexpr std::uint32_t kErrorSets = 64;
constexpr double kRange = 0.1;

double membership_sum(const Activation& a) {
  return a.membership[0] + a.membership[1];
}

TEST(FamMembership, PhaseMembershipsSumToOneAndStayInUnitRange) {
  for (int i = 0; i <= 10000; ++i) {
    const double phase = -1.0 + 3.0 * i / 10000.0;  // wraps across several cycles
    const Activation a = activate_phase(phase, kPhaseSets);
    EXPECT_NEAR(membership_sum(a), 1.0, 1e-12) << phase;
    for (int k = 0; k < 2; ++k) {
      EXPECT_GE(a.membership[k], 0.0);
      EXPECT_LE(a.membership[k], 1.0);
      EXPECT_LT(a.index[k], kPhaseSets);
    }
    EXPECT_EQ(a.index[1], (a.index[0] + 1) % kPhaseSets);
  }
}

TEST(FamMembership, ErrorMembershipsSumToOneInsideAndClampOutside) {
  for (int i = 0; i <= 10000; ++i) {
    const double error = -2 * kRange + 4 * kRange * i / 10000.0;
    const Activation a = activate_error(error, kErrorSets, kRange);
    EXPECT_NEAR(membership_sum(a), 1.0, 1e-12) << error;
    EXPECT_LT(a.index[1], kErrorSets);
  }
  const Activation below = activate_error(-5 * kRange, kErrorSets, kRange);
  EXPECT_EQ(below.index[0], 0u);
  EXPECT_DOUBLE_EQ(below.membership[0], 1.0);
  const Activation above = activate_error(5 * kRange, kErrorSets, kRange);
  EXPECT_EQ(above.index[1], kErrorSets - 1);
  EXPECT_DOUBLE_EQ(above.membership[1], 1.0);
}

TEST(FamMembership, SetCentreHasFullMembershipAsEquationOne) {
  // Centre k of the phase axis sits at k / sets; half a spacing away the membership is 1/2.
  const Activation centre = activate_phase(5.0 / kPhaseSets, kPhaseSets);
  EXPECT_EQ(centre.index[0], 5u);
  EXPECT_NEAR(centre.membership[0], 1.0, 1e-12);
  const Activation halfway = activate_phase(5.5 / kPhaseSets, kPhaseSets);
  EXPECT_NEAR(halfway.membership[0], 0.5, 1e-12);
  EXPECT_NEAR(halfway.membership[1], 0.5, 1e-12);
  // The error axis has a centre at zero only for an odd number of sets; check the first one.
  const Activation first = activate_error(-kRange, kErrorSets, kRange);
  EXPECT_EQ(first.index[0], 0u);
  EXPECT_NEAR(first.membership[0], 1.0, 1e-12);
}

TEST(FamTable, ConstantTableGivesThatConstantEverywhere) {
  Table table(kPhaseSets, kErrorSets, kRange);
  for (double& c : table.cells()) c = 0.0375;
  for (int i = 0; i < 500; ++i) {
    const double phase = i / 499.0;
    const double error = -0.15 + 0.3 * ((i * 37) % 500) / 499.0;
    EXPECT_NEAR(table.evaluate(phase, error), 0.0375, 1e-12);
  }
}

TEST(FamTable, OutputInterpolatesLinearlyBetweenTwoCells) {
  Table table(kPhaseSets, kErrorSets, kRange);
  const double spacing = 2 * kRange / (kErrorSets - 1);
  const double error_at_set_10 = -kRange + 10 * spacing;
  // Along phase: cells (3, 10) = 1 and (4, 10) = 3, everything else 0.
  table.cell(3, 10) = 1.0;
  table.cell(4, 10) = 3.0;
  for (double t : {0.0, 0.25, 0.5, 0.8, 1.0}) {
    const double phase = (3 + t) / kPhaseSets;
    EXPECT_NEAR(table.evaluate(phase, error_at_set_10), 1.0 + 2.0 * t, 1e-9) << t;
  }
  // Along error: cells (20, 30) = -2 and (20, 31) = 2.
  table.clear();
  table.cell(20, 30) = -2.0;
  table.cell(20, 31) = 2.0;
  for (double t : {0.0, 0.3, 0.5, 1.0}) {
    const double error = -kRange + (30 + t) * spacing;
    EXPECT_NEAR(table.evaluate(20.0 / kPhaseSets, error), -2.0 + 4.0 * t, 1e-9) << t;
  }
}

TEST(FamTable, PhaseWrapAroundIsContinuous) {
  Table table(kPhaseSets, kErrorSets, kRange);
  for (std::uint32_t p = 0; p < kPhaseSets; ++p) {
    for (std::uint32_t e = 0; e < kErrorSets; ++e) table.cell(p, e) = std::sin(0.7 * p + 0.3 * e);
  }
  for (double error : {-0.05, 0.0, 0.02}) {
    const double just_below_one = table.evaluate(1.0 - 1e-9, error);
    const double at_zero = table.evaluate(0.0, error);
    const double just_above_zero = table.evaluate(1e-9, error);
    EXPECT_NEAR(just_below_one, at_zero, 1e-6);
    EXPECT_NEAR(just_above_zero, at_zero, 1e-6);
    EXPECT_NEAR(table.evaluate(2.0 + 0.3, error), table.evaluate(0.3, error), 1e-12);
    EXPECT_NEAR(table.evaluate(-0.7, error), table.evaluate(0.3, error), 1e-12);
  }
}

// A point strictly inside a cell of each axis: two phase sets x two error sets are active.
struct InteriorPoint {
  double phase = (7 + 0.25) / kPhaseSets;
  double error = -kRange + (40 + 0.6) * (2 * kRange / (kErrorSets - 1));
};

TEST(FamLearning, EveryActiveRuleAddsAlphaEpsToTheFourActiveCells) {
  Table table(kPhaseSets, kErrorSets, kRange);
  const InteriorPoint at;
  table.learn(at.phase, at.error, 0.01, UpdateRule::kEveryActive, 0.0, 1.0);
  for (std::uint32_t p = 0; p < kPhaseSets; ++p) {
    for (std::uint32_t e = 0; e < kErrorSets; ++e) {
      const bool active = (p == 7 || p == 8) && (e == 40 || e == 41);
      EXPECT_DOUBLE_EQ(table.cell(p, e), active ? 0.01 : 0.0) << p << "," << e;
    }
  }
}

TEST(FamLearning, WeightedRuleScalesByMembershipAndMaxOnlyTouchesOneCell) {
  Table weighted(kPhaseSets, kErrorSets, kRange);
  const InteriorPoint at;
  weighted.learn(at.phase, at.error, 1.0, UpdateRule::kWeighted, 0.0, 10.0);
  EXPECT_NEAR(weighted.cell(7, 40), 0.75 * 0.4, 1e-9);
  EXPECT_NEAR(weighted.cell(8, 40), 0.25 * 0.4, 1e-9);
  EXPECT_NEAR(weighted.cell(7, 41), 0.75 * 0.6, 1e-9);
  EXPECT_NEAR(weighted.cell(8, 41), 0.25 * 0.6, 1e-9);

  Table max_only(kPhaseSets, kErrorSets, kRange);
  max_only.learn(at.phase, at.error, 1.0, UpdateRule::kMaxOnly, 0.0, 10.0);
  double total = 0;
  for (double c : max_only.cells()) total += c;
  EXPECT_DOUBLE_EQ(total, 1.0);
  EXPECT_DOUBLE_EQ(max_only.cell(7, 41), 1.0);
}

TEST(FamLearning, CellsWithZeroMembershipDoNotLearn) {
  Table table(kPhaseSets, kErrorSets, kRange);
  // Exactly on the centres: only one set per axis has non-zero membership.
  table.learn(9.0 / kPhaseSets, -kRange, 0.5, UpdateRule::kEveryActive, 0.0, 1.0);
  double total = 0;
  for (double c : table.cells()) total += c;
  EXPECT_DOUBLE_EQ(total, 0.5);
  EXPECT_DOUBLE_EQ(table.cell(9, 0), 0.5);
}

TEST(FamLearning, LeakForgetsAndLimitClampsCells) {
  Table table(kPhaseSets, kErrorSets, kRange);
  const InteriorPoint at;
  table.cell(7, 40) = 0.5;
  table.learn(at.phase, at.error, 0.0, UpdateRule::kEveryActive, 0.1, 1.0);
  EXPECT_NEAR(table.cell(7, 40), 0.45, 1e-12);
  for (int i = 0; i < 100; ++i)
    table.learn(at.phase, at.error, 0.1, UpdateRule::kEveryActive, 0, 0.3);
  EXPECT_DOUBLE_EQ(table.cell(8, 41), 0.3);
}

Learner::Inputs inputs(double phase, double desired, double measured, bool learn = true) {
  Learner::Inputs in;
  in.phase = phase;
  in.position_desired = desired;
  in.position_measured = measured;
  in.period_ticks = 400;
  in.learn = learn;
  return in;
}

TEST(FamLearner, NonFiniteInputsNeverReachTheTable) {
  Learner learner(kPhaseSets, kErrorSets, kRange);
  learner.set(Settings{.actuator_delay_ticks = 0});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  learner.step(inputs(0.1, 0.02, 0.0));
  const std::vector<double> before(learner.table().cells().begin(), learner.table().cells().end());
  const double held = learner.step(inputs(nan, 0.0, 0.0));
  learner.step(inputs(0.2, inf, 0.0));
  learner.step(inputs(0.2, 0.0, -inf));
  EXPECT_EQ(learner.counters().rejected_inputs, 3u);
  EXPECT_TRUE(std::isfinite(held));
  const std::vector<double> after(learner.table().cells().begin(), learner.table().cells().end());
  EXPECT_EQ(before, after);
}

TEST(FamLearner, OutputIsClampedToMaxCorrection) {
  Learner learner(kPhaseSets, kErrorSets, kRange);
  for (double& c : learner.table().cells()) c = 0.9;
  learner.set(Settings{.max_correction = 0.05, .learning = false});
  EXPECT_DOUBLE_EQ(learner.step(inputs(0.3, 0.0, 0.0)), 0.05);
}

TEST(FamLearner, FrozenLearningKeepsTableAndStillApplies) {
  Learner learner(kPhaseSets, kErrorSets, kRange);
  for (double& c : learner.table().cells()) c = 0.01;
  learner.set(Settings{.actuator_delay_ticks = 0});
  for (int i = 0; i < 50; ++i) {
    EXPECT_NEAR(learner.step(inputs(i / 50.0, 0.03, 0.0, /*learn=*/false)), 0.01, 1e-12);
  }
  EXPECT_EQ(learner.counters().updates, 0u);
  for (double c : learner.table().cells()) EXPECT_DOUBLE_EQ(c, 0.01);
}

TEST(FamLearner, SensorQueueAlignsDesiredWithDelayedMeasurement) {
  // The measurement is the desired position of 3 ticks ago: with a 3-tick sensor queue the
  // observed error is zero, so nothing is learned beyond the start-up ticks.
  Learner learner(kPhaseSets, kErrorSets, kRange);
  learner.set(Settings{.sensor_delay_ticks = 3, .actuator_delay_ticks = 0});
  std::vector<double> desired;
  for (int i = 0; i < 200; ++i) desired.push_back(0.1 * std::sin(0.05 * i));
  for (int i = 3; i < 200; ++i) {
    learner.step(inputs(i / 200.0, desired[i], desired[i - 3]));
    if (i >= 6) {
      EXPECT_NEAR(learner.last_error(), 0.0, 1e-15) << i;
    }
  }
  for (double c : learner.table().cells()) EXPECT_NEAR(c, 0.0, 1e-15);
}

TEST(FamLearner, ActuatorQueueCreditsTheInputsOfOneDelayAgo) {
  // Zero error everywhere except one tick: the update must land on the cells of the phase
  // `delay` ticks before that tick, not on the current phase.
  constexpr std::uint32_t kDelay = 12;
  constexpr int kTicksPerCycle = 360;  // 10 ticks per phase set
  Learner learner(kPhaseSets, kErrorSets, kRange);
  learner.set(Settings{.alpha = 1.0, .actuator_delay_ticks = kDelay});
  const int error_tick = 200;
  for (int i = 0; i <= error_tick; ++i) {
    const double measured = i == error_tick ? -0.01 : 0.0;
    learner.step(inputs(double(i) / kTicksPerCycle, 0.0, measured));
  }
  const Activation cause = activate_phase(double(error_tick - kDelay) / kTicksPerCycle, kPhaseSets);
  const Activation now = activate_phase(double(error_tick) / kTicksPerCycle, kPhaseSets);
  ASSERT_NE(cause.index[0], now.index[0]);
  const Activation zero_error = activate_error(0.0, kErrorSets, kRange);
  double credited = 0;
  for (int k = 0; k < 2; ++k) {
    if (cause.membership[k] > 0)
      credited += learner.table().cell(cause.index[k], zero_error.index[0]);
  }
  EXPECT_GT(credited, 0.0);
  for (std::uint32_t e = 0; e < kErrorSets; ++e) {
    EXPECT_DOUBLE_EQ(learner.table().cell(now.index[0], e), 0.0);
  }
}

TEST(FamLearner, PerCycleAlphaSumsToAlphaOverOneCycle) {
  // A constant error for one cycle: every_active touches each phase set on 2 * 400 / 36 updates;
  // per-cycle alpha makes the increments of a cell add up to about alpha * eps.
  Learner learner(kPhaseSets, 2, 10.0);
  learner.set(Settings{.alpha = 0.5,
                       .alpha_mode = AlphaMode::kPerCycle,
                       .actuator_delay_ticks = 0,
                       .max_correction = 1.0});
  for (int i = 0; i < 400; ++i) learner.step(inputs(i / 400.0, 0.02, 0.0));
  EXPECT_NEAR(learner.table().cell(10, 0), 0.5 * 0.02, 0.5 * 0.02 * 0.1);
}

// One cycle of 36 bins' worth of ticks (10 a bin) of the error `error(phase)`.
template <class Error>
void repeat_cycle(RepeatMeter& meter, std::uint64_t cycle, Error error) {
  for (int i = 0; i < 360; ++i) meter.add(i / 360.0, cycle, error(i / 360.0));
}

TEST(FamRepeatMeter, AnErrorThatRepeatsHasNoScatterAndOneThatHalvesHasAHalf) {
  RepeatMeter meter(kPhaseSets);
  const auto shape = [](double phase) { return 0.01 * std::sin(2 * M_PI * phase); };
  repeat_cycle(meter, 0, shape);
  repeat_cycle(meter, 1, shape);
  EXPECT_LT(meter.scatter_ratio(), 0) << "one cycle closed: nothing to compare";
  repeat_cycle(meter, 2, shape);  // closes cycle 1, the same as cycle 0
  EXPECT_NEAR(meter.scatter_ratio(), 0.0, 1e-12);
  repeat_cycle(meter, 3, [&](double phase) { return 0.5 * shape(phase); });
  repeat_cycle(meter, 4, shape);  // closes cycle 3: half of cycle 2's, a change of its own size
  EXPECT_NEAR(meter.scatter_ratio(), 1.0, 1e-9);
  meter.clear();
  EXPECT_LT(meter.scatter_ratio(), 0) << "a restart forgets the cycles before it";
}

TEST(FamLearner, TheLeakFadesAsTheMotionRepeats) {
  Learner learner(kPhaseSets, 2, 0.1);
  learner.set(Settings{.leak = 0.01, .leak_repeat_ratio = 0.5});
  EXPECT_EQ(learner.leak(), 0.01) << "the full leak until the motion has shown how it repeats";
  for (std::uint64_t cycle = 0; cycle < 3; ++cycle) {
    for (int i = 0; i < 360; ++i) {
      Learner::Inputs in = inputs(i / 360.0, 0.02 * std::sin(2 * M_PI * i / 360.0), 0.0, false);
      in.cycle = cycle;
      in.moving = true;
      learner.step(in);
    }
  }
  Learner::Inputs next = inputs(0.0, 0.0, 0.0, false);
  next.cycle = 3;
  next.moving = true;
  learner.step(next);
  EXPECT_NEAR(learner.leak(), 0.0, 1e-12) << "an error that repeats exactly: no forgetting";
  Settings full = learner.settings();
  full.leak_repeat_ratio = 0;
  learner.set(full);
  EXPECT_EQ(learner.leak(), 0.01) << "leak_repeat_ratio 0: the full leak always";
}

}  // namespace
}  // namespace jointd::fam
