// Trajectories: a keyframed motion reproduces the closed forms it was sampled from (the crouch's
// one harmonic, the gait's two) in position and velocity, is smooth and cyclic across the wrap,
// and the settle phase blends from the measured posture without a jump.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "closed_form_motions.hpp"
#include "motion/motion.hpp"

namespace jointd::motion {
namespace {

using test::ClosedCrouch;
using test::ClosedGait;
using test::keyframed;

// The largest difference from the closed form's position and velocity, over a fine grid of
// phases that are not keyframes.
template <class ClosedForm>
void expect_matches(const CyclicMotion& m, const ClosedForm& form, std::size_t joints) {
  std::vector<double> q(joints), v(joints);
  double worst_position = 0, worst_velocity = 0;
  for (int i = 0; i < 1000; ++i) {
    const double phase = (i + 0.37) / 1000.0;
    m.sample(phase, q, v);
    for (std::size_t j = 0; j < joints; ++j) {
      worst_position = std::max(worst_position, std::abs(q[j] - form.position(j, phase)));
      worst_velocity = std::max(worst_velocity, std::abs(v[j] - form.velocity(j, phase)));
    }
  }
  EXPECT_LT(worst_position, 1e-14);
  EXPECT_LT(worst_velocity, 1e-13);
}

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

TEST(KeyframedMotion, ReproducesTheCrouchAndIsCyclic) {
  const ClosedCrouch crouch{{0.1, -0.2}, {0.38, -0.61}, 8.0};
  const auto m = keyframed(crouch, 2);
  expect_matches(*m, crouch, 2);
  std::vector<double> q(2), v(2), end(2), a(2);
  m->sample(0.5, q, v);
  EXPECT_NEAR(q[0], 0.48, 1e-12);
  EXPECT_NEAR(q[1], -0.81, 1e-12);
  m->sample(1.0, end, v);
  EXPECT_NEAR(end[0], 0.1, 1e-12) << "phase 1 is phase 0";
  // The crouch's acceleration at rest: amplitude 2 pi^2 / period^2.
  m->sample_acceleration(0.0, a);
  EXPECT_NEAR(a[0], 0.38 * 2 * M_PI * M_PI / 64, 1e-12);
  expect_velocity_is_derivative(*m, 2);
}

TEST(KeyframedMotion, ReproducesTheGaitsTwoHarmonicsAcrossTheWrap) {
  const ClosedGait gait{{0.0, 0.3}, {{0.2, 0.05, 0.0}, {0.1, 0.02, 0.5}}, 2.0};
  const auto m = keyframed(gait, 2);
  expect_matches(*m, gait, 2);
  const auto rest = m->rest_posture();
  EXPECT_NEAR(rest[0], 0.0, 1e-12);
  EXPECT_NEAR(rest[1], 0.3, 1e-12);
  // Velocity and acceleration are continuous across the wrap (phase 1 - e to phase 0).
  std::vector<double> q0(2), v0(2), q1(2), v1(2), a0(2), a1(2);
  m->sample(1 - 1e-9, q1, v1);
  m->sample(0.0, q0, v0);
  m->sample_acceleration(1 - 1e-9, a1);
  m->sample_acceleration(0.0, a0);
  for (std::size_t j = 0; j < 2; ++j) {
    EXPECT_NEAR(q1[j], q0[j], 1e-8);
    EXPECT_NEAR(v1[j], v0[j], 1e-7);
    EXPECT_NEAR(a1[j], a0[j], 1e-6);
  }
  expect_velocity_is_derivative(*m, 2);
}

TEST(KeyframedMotion, TooFewKeyframesForAHarmonicDoNotReproduceIt) {
  // Four keyframes hold the second harmonic only at its Nyquist rate: the interpolant is
  // another curve through the same points.
  const ClosedGait gait{{0.0}, {{0.0, 0.2, 0.1}}, 1.0};
  const auto m = keyframed(gait, 1, 4);
  std::vector<double> q(1), v(1);
  m->sample(0.1, q, v);
  EXPECT_GT(std::abs(q[0] - gait.position(0, 0.1)), 1e-3);
}

TEST(JointPath, AHeldJointStandsStill) {
  const JointPath held(0.7);
  EXPECT_EQ(held.position(0.3), 0.7);
  EXPECT_EQ(held.rate(0.3), 0.0);
  EXPECT_EQ(held.curvature(0.3), 0.0);
}

TEST(Trajectory, SettlesFromTheMeasuredPostureThenCycles) {
  Trajectory trajectory(keyframed(ClosedCrouch{{0.2}, {0.4}, 4.0}, 1), 2.0);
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
