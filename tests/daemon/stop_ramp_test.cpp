// The stop ramp: started by a request or by the run's duration, a linear fall of the motor
// commands' scale to zero, finished on the tick that sent the zero command.
#include <gtest/gtest.h>

#include "core/stop_ramp.hpp"

namespace jointd::core {
namespace {

TEST(StopRamp, FallsLinearlyToZeroAndFinishesOnTheZeroTick) {
  StopRamp ramp(0.02, 0, 0.004);  // 5 ticks
  EXPECT_EQ(ramp.ticks(), 5u);
  ramp.check(false, 1e9);
  EXPECT_FALSE(ramp.ramping()) << "no duration, no request";
  EXPECT_FALSE(ramp.advance());
  ramp.check(true, 0.0);
  const double scales[] = {1.0, 0.8, 0.6, 0.4, 0.2, 0.0};
  for (int t = 0; t < 6; ++t) {
    ramp.check(true, 0.0);  // asked again: runs on, not from the start
    ASSERT_TRUE(ramp.ramping());
    EXPECT_DOUBLE_EQ(ramp.scale(), scales[t]) << t;
    EXPECT_EQ(ramp.advance(), t == 5) << t;
  }
  EXPECT_TRUE(ramp.advance()) << "stays finished";
}

TEST(StopRamp, StartsOnTheTickThatReachesTheDuration) {
  StopRamp ramp(0.2, 1.0, 0.004);
  int tick = 0;
  for (; !ramp.ramping(); ++tick) ramp.check(false, static_cast<double>(tick) * 0.004);
  EXPECT_EQ(tick - 1, 250);
  EXPECT_EQ(ramp.ticks(), 50u);
}

TEST(StopRamp, AtLeastOneTick) {
  StopRamp ramp(0, 0, 0.004);
  ramp.check(true, 0.0);
  EXPECT_EQ(ramp.scale(), 1.0);
  EXPECT_FALSE(ramp.advance());
  EXPECT_EQ(ramp.scale(), 0.0);
  EXPECT_TRUE(ramp.advance());
}

}  // namespace
}  // namespace jointd::core
