// Trajectories: the shapes (the crouch's raised cosine, the gait's two harmonics) start at
// their rest posture and their velocity and acceleration are the derivatives of their position;
// a keyframed motion sampled from them reproduces them in position and velocity, is smooth and
// cyclic across the wrap; the settle phase blends from the measured posture without a jump.
#include <gtest/gtest.h>

#include <cmath>
#include <memory>
#include <vector>

#include "keyframed_motions.hpp"
#include "motion/motion.hpp"

namespace jointd::motion {
namespace {

using test::keyframed;
using test::largest_difference;

// Over a fine grid of phases that are not keyframes.
void expect_matches(const CyclicMotion& keyed, const CyclicMotion& shape) {
  const auto [position, velocity] = largest_difference(keyed, shape, 1000, 0.37);
  EXPECT_LT(position, 1e-14);
  EXPECT_LT(velocity, 1e-13);
}

// Velocity the central difference of position, acceleration that of velocity.
void expect_derivatives(const CyclicMotion& m) {
  const std::size_t n = m.joints();
  std::vector<double> q0(n), q1(n), q(n), v0(n), v1(n), v(n), a(n);
  const double dphase = 1e-6, dt = dphase * m.period();
  for (int i = 0; i < 100; ++i) {
    const double phase = i / 100.0 + 0.5 * dphase;
    m.sample(phase - 0.5 * dphase, q0, v0);
    m.sample(phase + 0.5 * dphase, q1, v1);
    m.sample(phase, q, v);
    m.sample_acceleration(phase, a);
    for (std::size_t j = 0; j < n; ++j) {
      EXPECT_NEAR(v[j], (q1[j] - q0[j]) / dt, 1e-4 * (1 + std::abs(v[j]))) << "phase " << phase;
      EXPECT_NEAR(a[j], (v1[j] - v0[j]) / dt, 1e-3 * (1 + std::abs(a[j]))) << "phase " << phase;
    }
  }
}

TEST(RaisedCosineMotion, DipsByItsAmplitudeAndBackStillAtRest) {
  const RaisedCosineMotion crouch({0.1, -0.2}, {0.38, -0.61}, 8.0);
  const std::vector<double> rest = crouch.rest_posture();
  EXPECT_EQ(rest[0], 0.1);
  EXPECT_EQ(rest[1], -0.2);
  std::vector<double> q(2), v(2), a(2);
  crouch.sample(0.5, q, v);
  EXPECT_NEAR(q[0], 0.48, 1e-15);
  EXPECT_NEAR(q[1], -0.81, 1e-15);
  crouch.sample(0.0, q, v);
  EXPECT_EQ(v[0], 0.0);
  // Its acceleration at rest: amplitude 2 pi^2 / period^2.
  crouch.sample_acceleration(0.0, a);
  EXPECT_NEAR(a[0], 0.38 * 2 * M_PI * M_PI / 64, 1e-15);
  expect_derivatives(crouch);
}

TEST(TwoHarmonicsMotion, StartsAtRestWhateverItsShift) {
  const TwoHarmonicsMotion gait({0.0, 0.3}, {{0.2, 0.05, 0.0}, {0.1, 0.02, 0.5}}, 2.0);
  const std::vector<double> rest = gait.rest_posture();
  EXPECT_EQ(rest[0], 0.0);
  EXPECT_EQ(rest[1], 0.3);
  std::vector<double> q(2), v(2);
  gait.sample(0.25, q, v);  // sin(pi / 2) = 1, sin(pi) = 0
  EXPECT_NEAR(q[0], 0.2, 1e-15);
  expect_derivatives(gait);
}

TEST(KeyframedMotion, ReproducesTheCrouchAndIsCyclic) {
  const RaisedCosineMotion crouch({0.1, -0.2}, {0.38, -0.61}, 8.0);
  const auto m = keyframed(crouch);
  expect_matches(*m, crouch);
  std::vector<double> q(2), v(2), end(2), a(2), shape_a(2);
  m->sample(1.0, end, v);
  EXPECT_NEAR(end[0], 0.1, 1e-12) << "phase 1 is phase 0";
  m->sample_acceleration(0.0, a);
  crouch.sample_acceleration(0.0, shape_a);
  EXPECT_NEAR(a[0], shape_a[0], 1e-12);
  expect_derivatives(*m);
}

TEST(KeyframedMotion, ReproducesTheGaitsTwoHarmonicsAcrossTheWrap) {
  const TwoHarmonicsMotion gait({0.0, 0.3}, {{0.2, 0.05, 0.0}, {0.1, 0.02, 0.5}}, 2.0);
  const auto m = keyframed(gait);
  expect_matches(*m, gait);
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
  expect_derivatives(*m);
}

TEST(KeyframedMotion, TooFewKeyframesForAHarmonicDoNotReproduceIt) {
  // Four keyframes hold the second harmonic only at its Nyquist rate: the interpolant is
  // another curve through the same points.
  const TwoHarmonicsMotion gait({0.0}, {{0.0, 0.2, 0.1}}, 1.0);
  const auto m = keyframed(gait, 4);
  EXPECT_GT(largest_difference(*m, gait, 10).first, 1e-3);
}

TEST(JointPath, AHeldJointStandsStill) {
  const JointPath held(0.7);
  EXPECT_EQ(held.position(0.3), 0.7);
  EXPECT_EQ(held.rate(0.3), 0.0);
  EXPECT_EQ(held.curvature(0.3), 0.0);
}

TEST(Trajectory, SettlesFromTheMeasuredPostureThenCycles) {
  Trajectory trajectory(
      std::make_unique<RaisedCosineMotion>(std::vector<double>{0.2}, std::vector<double>{0.4}, 4.0),
      2.0);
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
