// The cycle statistics: RMS and largest error of known errors, the body's tilt and height, the
// joints whose learning was frozen, one record a closed cycle and none before a cycle had a tick.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "core/cycle_statistics.hpp"

namespace jointd::core {
namespace {

std::vector<jointd_joint_signals> errors(double first, double second) {
  std::vector<jointd_joint_signals> signals(2);
  signals[0].position_desired = 1.0 + first;
  signals[0].position_measured = 1.0;
  signals[1].position_measured = -second;
  return signals;
}

hal::BaseState body(double roll, double pitch, double height) {
  return hal::BaseState{true, roll, pitch, height};
}

TEST(CycleStatistics, NoRecordBeforeACycleHadATick) {
  CycleStatistics statistics(2);
  CycleRecord record;
  record.cycle = 99;
  EXPECT_FALSE(statistics.close(1.0, {}, record));
  statistics.begin(0, body(0, 0, 0.8));
  EXPECT_FALSE(statistics.close(1.0, {}, record));
  EXPECT_EQ(record.cycle, 99u) << "untouched";
}

TEST(CycleStatistics, RmsMaxTiltHeightAndFrozenJointsOfACycle) {
  CycleStatistics statistics(2);
  statistics.begin(3, body(0, 0, 0.8));
  statistics.accumulate(errors(0.1, -0.2), body(0.05, -0.1, 0.7));
  statistics.mark_frozen(1);
  statistics.accumulate(errors(-0.3, 0.0), body(0.2, 0.0, 0.75));
  CycleRecord record;
  ASSERT_TRUE(statistics.close(12.5, {}, record));
  EXPECT_EQ(record.cycle, 3u);
  EXPECT_EQ(record.end_time, 12.5);
  EXPECT_EQ(record.joint_count, 2u);
  EXPECT_NEAR(record.rms[0], std::sqrt((0.01 + 0.09) / 2), 1e-12);
  EXPECT_NEAR(record.rms[1], std::sqrt(0.04 / 2), 1e-12);
  EXPECT_NEAR(record.max_abs[0], 0.3, 1e-12);
  EXPECT_NEAR(record.max_abs[1], 0.2, 1e-12);
  EXPECT_EQ(record.max_tilt, 0.2);
  EXPECT_EQ(record.min_height, 0.7);
  EXPECT_EQ(record.learning_frozen, 0b10u);
}

TEST(CycleStatistics, EachCycleStartsAfresh) {
  CycleStatistics statistics(2);
  statistics.begin(0, body(0, 0, 0.8));
  statistics.mark_frozen(0);
  statistics.accumulate(errors(0.5, 0.5), body(0.3, 0.3, 0.6));
  CycleRecord first;
  ASSERT_TRUE(statistics.close(2.0, {}, first));
  EXPECT_FALSE(statistics.close(2.0, {}, first)) << "one record a cycle";

  statistics.begin(1, hal::BaseState{});
  statistics.accumulate(errors(0.1, 0.0), hal::BaseState{});
  CycleRecord second;
  ASSERT_TRUE(statistics.close(4.0, {}, second));
  EXPECT_EQ(second.cycle, 1u);
  EXPECT_NEAR(second.rms[0], 0.1, 1e-12);
  EXPECT_EQ(second.max_abs[1], 0.0);
  EXPECT_EQ(second.learning_frozen, 0u);
  EXPECT_EQ(second.max_tilt, 0.0) << "no body measured";
  EXPECT_EQ(second.min_height, 0.0);
}

balance::BalanceSample balance_at(double x, double y, double margin) {
  balance::BalanceSample s;
  s.valid = true;
  s.cop = {x, y};
  s.margin = margin;
  return s;
}

TEST(CycleStatistics, BalanceOfACycle) {
  CycleStatistics statistics(2);
  statistics.begin(0, body(0, 0, 0.8));
  statistics.accumulate(errors(0, 0), body(0, 0, 0.8));
  // The centre of pressure at (0.01 ± 0.003, 0.002): an excursion of 3 mm about its mean.
  statistics.accumulate_balance(balance_at(0.013, 0.002, 0.05), 0.004, 0.01, nullptr);
  statistics.accumulate_balance(balance_at(0.007, 0.002, 0.008), 0.004, 0.01, nullptr);
  statistics.accumulate_balance(balance::BalanceSample{}, 0.004, 0.01,
                                nullptr);  // unmeasured: ignored
  CycleRecord record;
  ASSERT_TRUE(statistics.close(1.0, {}, record));
  EXPECT_NEAR(record.balance.measured_s, 0.008, 1e-12);
  EXPECT_NEAR(record.balance.min_margin, 0.008, 1e-12);
  EXPECT_NEAR(record.balance.stance_min_margin, 0.008, 1e-12) << "no gait: every tick is stance";
  EXPECT_NEAR(record.balance.cop_excursion, 0.003, 1e-9);
  EXPECT_NEAR(record.balance.near_edge_s, 0.004, 1e-12);
  // The next cycle starts from nothing.
  statistics.begin(1, body(0, 0, 0.8));
  statistics.accumulate(errors(0, 0), body(0, 0, 0.8));
  statistics.accumulate_balance(balance_at(0.1, 0.1, 0.04), 0.004, 0.01, nullptr);
  ASSERT_TRUE(statistics.close(2.0, {}, record));
  EXPECT_NEAR(record.balance.min_margin, 0.04, 1e-12);
  EXPECT_NEAR(record.balance.cop_excursion, 0.0, 1e-9);
  EXPECT_EQ(record.balance.near_edge_s, 0.0);
}

// A gait's cycle: the stance margin and the ZMP error over its single supports only, the steps
// its plan began (not the wrap back to the stride's start), the pelvis's travel.
TEST(CycleStatistics, GaitOfACycle) {
  CycleStatistics statistics(2);
  hal::BaseState start = body(0, 0, 0.8), end = start;
  start.placed = end.placed = true;
  start.x = 1.0;
  end.x = 1.3;
  end.y = 0.04;
  const motion::GaitPoint double_support{0.0, 0.0, 0, 2.5};
  const motion::GaitPoint left{0.01, 0.05, 1, 3.2};
  const motion::GaitPoint right{0.02, -0.05, 2, 4.1};
  statistics.accumulate_gait(right);  // the previous cycle's last tick
  statistics.begin(0, start);
  statistics.accumulate(errors(0, 0), start);
  statistics.accumulate_gait(double_support);  // the wrap: no step
  statistics.accumulate_balance(balance_at(0.0, 0.0, 0.001), 0.004, 0.01, &double_support);
  statistics.accumulate_gait(left);
  statistics.accumulate_balance(balance_at(0.013, 0.05, 0.02), 0.004, 0.01, &left);
  statistics.accumulate_gait(right);
  statistics.accumulate_balance(balance_at(0.02, -0.046, 0.03), 0.004, 0.01, &right);
  CycleRecord record;
  ASSERT_TRUE(statistics.close(1.4, end, record));
  EXPECT_NEAR(record.balance.min_margin, 0.001, 1e-12);
  EXPECT_NEAR(record.balance.stance_min_margin, 0.02, 1e-12);
  EXPECT_EQ(record.gait.steps, 2u);
  EXPECT_NEAR(record.gait.distance, std::hypot(0.3, 0.04), 1e-12);
  EXPECT_NEAR(record.gait.zmp_error, std::sqrt((0.003 * 0.003 + 0.004 * 0.004) / 2), 1e-12);
  EXPECT_NEAR(record.gait.zmp_measured_s, 0.008, 1e-12);
}

// The run report's and the live view's walk: cycles added, the ZMP error's RMS over all the
// measured time (a short cycle weighs less), nothing measured leaving it 0.
TEST(WalkTotals, AddsTheCyclesAndWeighsTheirZmpErrorByTheTimeMeasured) {
  WalkTotals walk;
  EXPECT_EQ(walk.total().steps, 0u);
  EXPECT_EQ(walk.total().zmp_error, 0.0);
  walk.add(CycleGait{.distance = 0.16, .steps = 2, .zmp_error = 0.010, .zmp_measured_s = 0.9});
  walk.add(CycleGait{.distance = 0.17, .steps = 2, .zmp_error = 0.020, .zmp_measured_s = 0.3});
  walk.add(CycleGait{.distance = 0.01, .steps = 0, .zmp_error = 0, .zmp_measured_s = 0});
  const CycleGait total = walk.total();
  EXPECT_EQ(total.steps, 4u);
  EXPECT_NEAR(total.distance, 0.34, 1e-12);
  EXPECT_NEAR(total.zmp_measured_s, 1.2, 1e-12);
  EXPECT_NEAR(total.zmp_error, std::sqrt((0.01 * 0.01 * 0.9 + 0.02 * 0.02 * 0.3) / 1.2), 1e-12);
}

}  // namespace
}  // namespace jointd::core
