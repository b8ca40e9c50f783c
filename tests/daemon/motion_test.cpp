// Trajectories: the crouch and the gait are smooth and cyclic, velocities are the derivatives of
// the positions, and the settle phase blends from the measured posture without a jump.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "motion/motion.hpp"

namespace jointd::motion {
namespace {

void expect_velocity_is_derivative(const CyclicMotion& m, std::size_t joints) {
  std::vector<double> q0(joints), q1(joints), v(joints), scratch(joints);
  const double dphase = 1e-6;
  for (int i = 0; i < 100; ++i) {
    const double phase = i / 100.0;
    m.sample(phase, q0, v);
    m.sample(phase + dphase, q1, scratch);
    for (std::size_t j = 0; j < joints; ++j) {
      const double numeric = (q1[j] - q0[j]) / (dphase * m.period());
      EXPECT_NEAR(v[j], numeric, 1e-4 * (1 + std::abs(v[j]))) << "phase " << phase;
    }
  }
}

TEST(Crouch, ReachesRestPlusAmplitudeAtHalfCycleAndIsCyclic) {
  const Crouch crouch({0.1, -0.2}, {0.38, -0.61}, 8.0);
  std::vector<double> q(2), v(2);
  crouch.sample(0.0, q, v);
  EXPECT_NEAR(q[0], 0.1, 1e-12);
  EXPECT_NEAR(v[0], 0.0, 1e-12);
  crouch.sample(0.5, q, v);
  EXPECT_NEAR(q[0], 0.48, 1e-12);
  EXPECT_NEAR(q[1], -0.81, 1e-12);
  EXPECT_NEAR(v[1], 0.0, 1e-12);
  std::vector<double> end(2);
  crouch.sample(1.0, end, v);
  EXPECT_NEAR(end[0], 0.1, 1e-12);
  expect_velocity_is_derivative(crouch, 2);
}

TEST(Gait, StartsAtRestAndVelocityMatches) {
  const Gait gait({0.0, 0.3}, {{0.2, 0.05, 0.0}, {0.1, 0.02, 0.5}}, 2.0);
  const auto rest = gait.rest_posture();
  EXPECT_NEAR(rest[0], 0.0, 1e-12);
  EXPECT_NEAR(rest[1], 0.3, 1e-12);
  expect_velocity_is_derivative(gait, 2);
}

TEST(Trajectory, SettlesFromTheMeasuredPostureThenCycles) {
  Trajectory trajectory(
      std::make_unique<Crouch>(std::vector<double>{0.2}, std::vector<double>{0.4}, 4.0), 2.0);
  trajectory.set_start_posture(std::vector<double>{-0.1});
  std::vector<double> q(1), v(1);
  Setpoints s{q, v};
  trajectory.sample(0.0, s);
  EXPECT_NEAR(q[0], -0.1, 1e-12);
  EXPECT_NEAR(v[0], 0.0, 1e-12);
  EXPECT_FALSE(s.cyclic);
  trajectory.sample(1.0, s);
  EXPECT_NEAR(q[0], 0.05, 1e-12);  // halfway by symmetry of the quintic blend
  trajectory.sample(2.0, s);
  EXPECT_TRUE(s.cyclic);
  EXPECT_NEAR(q[0], 0.2, 1e-12);
  trajectory.sample(2.0 + 4.0 * 2.5, s);
  EXPECT_EQ(s.cycle, 2u);
  EXPECT_NEAR(s.phase, 0.5, 1e-9);
  EXPECT_NEAR(q[0], 0.6, 1e-9);
}

}  // namespace
}  // namespace jointd::motion
