// The recovery blend: nothing without a fault; after one, the command moves from where the joint
// came back into the motion's along the smoothstep, with the feedforward scaled alike, and is the
// motion's own after exactly the blend's ticks.
#include <gtest/gtest.h>

#include "core/recovery_blend.hpp"

namespace jointd::core {
namespace {

TEST(RecoveryBlend, TicksFromTheBlendTimeAndTheTrajectoryPeriod) {
  EXPECT_EQ(RecoveryBlend::ticks_for(0.5, 0.004 * 5), 25u);
  EXPECT_EQ(RecoveryBlend::ticks_for(0.0, 0.02), 0u);
  EXPECT_EQ(smoothstep(0.0), 0.0);
  EXPECT_EQ(smoothstep(0.5), 0.5);
  EXPECT_EQ(smoothstep(1.0), 1.0);
}

TEST(RecoveryBlend, NothingWithoutAFault) {
  RecoveryBlend blend(2, 4);
  for (int t = 0; t < 10; ++t) {
    EXPECT_FALSE(blend.observe(0, true, 0.1 * t));
    double commanded = 1.0, feedforward = 2.0;
    blend.apply(0, commanded, feedforward);
    EXPECT_EQ(commanded, 1.0);
    EXPECT_EQ(feedforward, 2.0);
  }
}

TEST(RecoveryBlend, BlendsFromWhereTheJointCameBackAlongTheSmoothstep) {
  RecoveryBlend blend(2, 4);
  EXPECT_FALSE(blend.observe(1, false, 9.0)) << "lost: no command to blend yet";
  EXPECT_FALSE(blend.observe(1, false, 9.0));
  EXPECT_FALSE(blend.observe(0, true, 5.0)) << "the other joint is not affected";
  const double from = 0.3, target = 1.0, velocity = 2.0;
  const double weights[] = {0.0, 0.15625, 0.5, 0.84375};
  for (int t = 0; t < 4; ++t) {
    EXPECT_TRUE(blend.observe(1, true, t == 0 ? from : 7.0)) << t;
    double commanded = target, feedforward = velocity;
    blend.apply(1, commanded, feedforward);
    EXPECT_DOUBLE_EQ(commanded, from + weights[t] * (target - from)) << t;
    EXPECT_DOUBLE_EQ(feedforward, weights[t] * velocity) << t;
  }
  EXPECT_FALSE(blend.observe(1, true, 7.0)) << "done after exactly 4 ticks";
  double commanded = target, feedforward = velocity;
  blend.apply(1, commanded, feedforward);
  EXPECT_EQ(commanded, target);
  EXPECT_EQ(feedforward, velocity);
}

TEST(RecoveryBlend, AFaultDuringABlendStartsItAgainFromTheNewPosition) {
  RecoveryBlend blend(1, 3);
  blend.observe(0, false, 0.0);
  blend.observe(0, true, 0.5);
  double commanded = 1.0, feedforward = 1.0;
  blend.apply(0, commanded, feedforward);
  blend.observe(0, false, 0.0);
  EXPECT_TRUE(blend.observe(0, true, -0.25));
  commanded = 1.0;
  blend.apply(0, commanded, feedforward);
  EXPECT_EQ(commanded, -0.25) << "w = 0 at the start of the new blend";
}

TEST(RecoveryBlend, NoBlendTicksMeansTheCommandAtOnce) {
  RecoveryBlend blend(1, 0);
  blend.observe(0, false, 0.0);
  EXPECT_FALSE(blend.observe(0, true, 0.5));
}

}  // namespace
}  // namespace jointd::core
