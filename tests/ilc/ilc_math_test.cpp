// The ILC's arithmetic on the core library: the band-limiting projection Q, the lead as a rotation
// of harmonics, interpolation over the wrapping phase, and the once-per-cycle update with its gain,
// rate limit and clamp.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <vector>

#include "ilc.hpp"

namespace jointd::ilc {
namespace {

constexpr std::uint32_t kNodes = 72;
constexpr double kTwoPi = 2 * std::numbers::pi;

// A node table of harmonics 0..5: x(phi) = 0.1 + sum_k (0.02 k cos + 0.01 / k sin)(2 pi k phi).
double harmonic_value(double phase, std::uint32_t up_to) {
  double x = 0.1;
  for (std::uint32_t k = 1; k <= up_to; ++k) {
    x += 0.02 * k * std::cos(kTwoPi * k * phase) + 0.01 / k * std::sin(kTwoPi * k * phase);
  }
  return x;
}
std::vector<double> harmonic_table(std::uint32_t up_to) {
  std::vector<double> table(kNodes);
  for (std::uint32_t n = 0; n < kNodes; ++n) table[n] = harmonic_value(double(n) / kNodes, up_to);
  return table;
}

TEST(IlcProjection, KeepsExactlyTheHarmonicsOfTheBand) {
  const HarmonicBasis basis(kNodes);
  const std::vector<double> full = harmonic_table(5);
  const std::vector<double> band = harmonic_table(2);
  std::vector<double> projected(kNodes);
  basis.project(full, 2, projected);
  for (std::uint32_t n = 0; n < kNodes; ++n) EXPECT_NEAR(projected[n], band[n], 1e-12) << n;

  const Spectrum s = basis.analyse(full, 5);
  EXPECT_NEAR(s.cosine[0], 0.1, 1e-12);
  for (std::uint32_t k = 1; k <= 5; ++k) {
    EXPECT_NEAR(s.cosine[k], 0.02 * k, 1e-12) << k;
    EXPECT_NEAR(s.sine[k], 0.01 / k, 1e-12) << k;
  }
}

TEST(IlcProjection, IsIdempotent) {
  const HarmonicBasis basis(kNodes);
  // A square wave has every odd harmonic: far outside any band.
  std::vector<double> square(kNodes);
  for (std::uint32_t n = 0; n < kNodes; ++n) square[n] = n < kNodes / 2 ? 0.05 : -0.03;
  for (std::uint32_t h = 0; h <= kMaxHarmonics; ++h) {
    std::vector<double> once(kNodes);
    std::vector<double> twice(kNodes);
    basis.project(square, h, once);
    basis.project(once, h, twice);
    for (std::uint32_t n = 0; n < kNodes; ++n) EXPECT_NEAR(twice[n], once[n], 1e-12) << h;
  }
}

TEST(IlcProjection, ConstantStaysConstantInEveryBand) {
  const HarmonicBasis basis(kNodes);
  const std::vector<double> constant(kNodes, -0.0425);
  for (std::uint32_t h = 0; h <= kMaxHarmonics; ++h) {
    std::vector<double> projected(kNodes);
    basis.project(constant, h, projected);
    for (double x : projected) EXPECT_NEAR(x, -0.0425, 1e-12) << h;
  }
}

TEST(IlcProjection, RefusesTooFewNodesForTheBand) {
  EXPECT_THROW(HarmonicBasis(kMinNodes - 1), std::invalid_argument);
  EXPECT_NO_THROW(HarmonicBasis{kMinNodes});
}

TEST(IlcLead, ShiftedSpectrumIsTheTableReadAhead) {
  const HarmonicBasis basis(kNodes);
  const double shift = 0.03;  // e.g. 12 ticks of a 400-tick cycle
  const Spectrum ahead = shifted(basis.analyse(harmonic_table(3), 3), 3, shift);
  std::vector<double> table(kNodes);
  basis.synthesise(ahead, 3, table);
  for (std::uint32_t n = 0; n < kNodes; ++n) {
    EXPECT_NEAR(table[n], harmonic_value(double(n) / kNodes + shift, 3), 1e-12) << n;
  }
}

TEST(IlcTable, InterpolatesLinearlyBetweenNodes) {
  Learner learner(kNodes);
  learner.table()[10] = 0.01;
  learner.table()[11] = 0.03;
  for (double t : {0.0, 0.25, 0.5, 0.9, 1.0}) {
    EXPECT_NEAR(learner.evaluate((10 + t) / kNodes), 0.01 + 0.02 * t, 1e-12) << t;
  }
  EXPECT_NEAR(learner.evaluate(9.5 / kNodes), 0.005, 1e-12);
}

TEST(IlcTable, PhaseWrapsContinuouslyFromTheLastNodeToTheFirst) {
  Learner learner(kNodes);
  learner.table()[kNodes - 1] = 0.04;
  learner.table()[0] = 0.02;
  EXPECT_NEAR(learner.evaluate((kNodes - 0.5) / kNodes), 0.03, 1e-12);
  EXPECT_NEAR(learner.evaluate(1.0 - 1e-12), learner.evaluate(0.0), 1e-9);
  EXPECT_NEAR(learner.evaluate(1.0), learner.evaluate(0.0), 1e-12);
  EXPECT_NEAR(learner.evaluate(-0.5 / kNodes), 0.03, 1e-12);
  EXPECT_NEAR(learner.evaluate(2.0 + 0.25 / kNodes), learner.evaluate(0.25 / kNodes), 1e-12);
}

TEST(IlcTable, OutputIsClampedToMaxCorrection) {
  Learner learner(kNodes);
  Settings s;
  s.max_correction = 0.05;
  learner.set(s);
  for (double& u : learner.table()) u = 0.3;
  EXPECT_DOUBLE_EQ(learner.evaluate(0.4), 0.05);
}

Settings unlimited(double gain, std::uint32_t harmonics) {
  Settings s;
  s.learning_gain = gain;
  s.harmonics = harmonics;
  s.rate_limit = 1.0;
  s.max_correction = 1.0;
  return s;
}

TEST(IlcUpdate, AddsTheGainTimesTheReadAheadErrorInTheBand) {
  Learner learner(kNodes);
  learner.set(unlimited(0.3, 2));
  // The error of harmonic 1, read a tenth of a cycle ahead, plus harmonic 4 that Q must drop.
  std::vector<double> error(kNodes);
  for (std::uint32_t n = 0; n < kNodes; ++n) {
    const double phi = double(n) / kNodes;
    error[n] = 0.02 * std::sin(kTwoPi * phi) + 0.01 * std::cos(kTwoPi * 4 * phi);
  }
  learner.learn(error, 0.1);
  for (std::uint32_t n = 0; n < kNodes; ++n) {
    const double phi = double(n) / kNodes;
    EXPECT_NEAR(learner.table()[n], 0.3 * 0.02 * std::sin(kTwoPi * (phi + 0.1)), 1e-12) << n;
  }
  EXPECT_EQ(learner.counters().updates, 1u);
}

TEST(IlcUpdate, AGainChangeActsFromTheNextUpdate) {
  Learner learner(kNodes);
  const std::vector<double> error(kNodes, 0.01);
  learner.set(unlimited(0.3, 2));
  learner.learn(error, 0.0);
  EXPECT_NEAR(learner.table()[5], 0.003, 1e-12);
  learner.set(unlimited(0.7, 2));
  EXPECT_NEAR(learner.table()[5], 0.003, 1e-12) << "setting the gain leaves the table alone";
  learner.learn(error, 0.0);
  EXPECT_NEAR(learner.table()[5], 0.010, 1e-12);
}

TEST(IlcUpdate, RateLimitBoundsEachNodesChangePerCycle) {
  Learner learner(kNodes);
  Settings s = unlimited(1.0, 2);
  s.rate_limit = 0.004;
  learner.set(s);
  std::vector<double> error(kNodes);
  for (std::uint32_t n = 0; n < kNodes; ++n) error[n] = 0.05 * std::cos(kTwoPi * n / kNodes);
  std::vector<double> before(learner.table().begin(), learner.table().end());
  for (int cycle = 0; cycle < 5; ++cycle) {
    learner.learn(error, 0.0);
    for (std::uint32_t n = 0; n < kNodes; ++n) {
      EXPECT_LE(std::abs(learner.table()[n] - before[n]), 0.004 + 1e-15);
      before[n] = learner.table()[n];
    }
  }
  EXPECT_GT(learner.counters().rate_limited, 0u);
  // After 5 cycles the peak is 5 rate limits, not the 0.05 one unlimited update would give.
  EXPECT_NEAR(learner.table()[0], 5 * 0.004, 1e-12);
}

TEST(IlcUpdate, ClampBoundsEveryNode) {
  Learner learner(kNodes);
  Settings s = unlimited(1.0, 2);
  s.max_correction = 0.03;
  learner.set(s);
  const std::vector<double> error(kNodes, 0.02);
  for (int cycle = 0; cycle < 4; ++cycle) learner.learn(error, 0.0);
  for (double u : learner.table()) EXPECT_DOUBLE_EQ(u, 0.03);
  EXPECT_GT(learner.counters().clamped, 0u);
}

Learner::Inputs moving_tick(std::size_t t, std::size_t ticks_per_cycle) {
  Learner::Inputs in;
  in.phase = double(t % ticks_per_cycle) / ticks_per_cycle;
  in.position_desired = 0.1;
  in.position_measured = 0.09;
  in.period_ticks = static_cast<double>(ticks_per_cycle);
  in.cycle = t / ticks_per_cycle;
  in.moving = true;
  return in;
}

TEST(IlcCycles, CountsWhatItLearnedFromSkippedAndRejected) {
  constexpr std::size_t kTicks = 100;
  Learner learner(kNodes);
  std::size_t t = 0;
  for (; t <= kTicks; ++t) learner.step(moving_tick(t, kTicks));
  EXPECT_EQ(learner.counters().updates, 0u);
  EXPECT_EQ(learner.counters().skipped_cycles, 1u) << "the first cycle";
  for (; t <= 2 * kTicks; ++t) learner.step(moving_tick(t, kTicks));
  EXPECT_EQ(learner.counters().updates, 1u);
  EXPECT_NEAR(learner.table()[0], 0.3 * 0.01, 1e-12) << "L times the constant error";
  Learner::Inputs broken = moving_tick(t++, kTicks);
  broken.position_measured = std::numeric_limits<double>::infinity();
  learner.step(broken);
  for (; t <= 3 * kTicks; ++t) learner.step(moving_tick(t, kTicks));
  EXPECT_EQ(learner.counters().rejected_inputs, 1u);
  EXPECT_EQ(learner.counters().skipped_cycles, 2u);
  EXPECT_EQ(learner.counters().updates, 1u);
}

// A joint that follows the correction one tick late and whose sensor reports its position
// `kSensorDelay` ticks late; the largest difference between the learned table and the
// disturbance it should cancel, after 40 cycles with the given sensor queue.
double table_error_with_sensor_queue(std::uint32_t queue_ticks) {
  constexpr std::size_t kSensorDelay = 5;
  constexpr std::size_t kTicks = 200;
  const auto disturbance = [](double phase) { return 0.01 + 0.02 * std::sin(kTwoPi * phase); };
  Learner learner(kNodes);
  Settings s;
  s.lead_ticks = 1;
  s.sensor_delay_ticks = queue_ticks;
  learner.set(s);
  std::vector<double> positions;
  double correction = 0;
  for (std::size_t t = 0; t < 40 * kTicks; ++t) {
    const double phase = double(t % kTicks) / kTicks;
    const double desired = 0.3 * std::sin(kTwoPi * phase);
    positions.push_back(desired + correction - disturbance(phase));
    Learner::Inputs in;
    in.phase = phase;
    in.position_desired = desired;
    in.position_measured = positions[t < kSensorDelay ? 0 : t - kSensorDelay];
    in.period_ticks = kTicks;
    in.cycle = t / kTicks;
    in.moving = true;
    correction = learner.step(in);
  }
  double worst = 0;
  for (std::uint32_t n = 0; n < kNodes; ++n) {
    const double meets = double(n) / kNodes + 1.0 / kTicks;  // one tick later
    worst = std::max(worst, std::abs(learner.table()[n] - disturbance(meets)));
  }
  return worst;
}

TEST(IlcSensorQueue, ADelayedMeasurementIsComparedWithTheDesiredOfItsTime) {
  // The error belongs to the phase of its time, so the lead stays the actuator's one tick.
  EXPECT_LT(table_error_with_sensor_queue(5), 1e-4);
  // Without the queue the error holds the trajectory's motion over 5 ticks (about 0.05 rad).
  EXPECT_GT(table_error_with_sensor_queue(0), 0.01);
}

}  // namespace
}  // namespace jointd::ilc
