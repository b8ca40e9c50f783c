#include "pi_loop.hpp"

#include <gtest/gtest.h>
#include <jointd/controller_plugin.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "pi_params.hpp"
#include "velocity_plant.hpp"

namespace jointd::pi {
namespace {

constexpr double kPeriod = 0.004;  // 250 Hz joint loop
constexpr int kTicksPerSecond = 250;

constexpr auto kDefaultValues = plugin::default_values(kPiParams);

PiSettings default_settings() {
  return pi_settings_from(kDefaultValues);
}

// Runs loop and plant together for `ticks` at a fixed setpoint; returns the largest velocity seen.
double run(PiLoop& loop, test::VelocityPlant& plant, double setpoint, int ticks) {
  double peak = plant.velocity();
  for (int i = 0; i < ticks; ++i) {
    peak = std::max(peak, plant.step(loop.update(setpoint, plant.velocity())));
  }
  return peak;
}

TEST(PiLoop, StepResponseSettlesOnTheSetpointDespiteALoad) {
  PiLoop loop(kPeriod, default_settings());
  test::VelocityPlant plant(kPeriod);
  plant.set_load(1.0);
  run(loop, plant, 2.0, 3 * kTicksPerSecond);
  EXPECT_NEAR(plant.velocity(), 2.0, 1e-4);
  EXPECT_FALSE(loop.saturated());
  // The integral, not the proportional term, carries the steady voltage: (2 + 1) / g.
  EXPECT_NEAR(loop.integral(), 3.0 / test::VelocityPlant::kGain, 1e-2);
}

TEST(PiLoop, WithoutIntegralGainASteadyStateErrorRemains) {
  PiSettings settings = default_settings();
  settings.ki = 0.0;
  PiLoop loop(kPeriod, settings);
  test::VelocityPlant plant(kPeriod);
  plant.set_load(1.0);
  run(loop, plant, 2.0, 2 * kTicksPerSecond);
  // Proportional only: ω = g·Kp·(2 − ω) − load, so ω = (2·g·Kp − 1) / (1 + g·Kp).
  const double g_kp = test::VelocityPlant::kGain * settings.kp;
  EXPECT_NEAR(plant.velocity(), (2.0 * g_kp - 1.0) / (1.0 + g_kp), 1e-6);
  EXPECT_GT(2.0 - plant.velocity(), 0.5);
}

TEST(PiLoop, OutputStaysInsideTheLimit) {
  PiLoop loop(kPeriod, default_settings());
  EXPECT_DOUBLE_EQ(loop.update(100.0, 0.0), 24.0);
  EXPECT_TRUE(loop.saturated());
  EXPECT_DOUBLE_EQ(loop.update(-100.0, 0.0), -24.0);
}

// The joint is held back by a load it cannot overcome (a leg pushing against the ground) for one
// second, then released: a wound-up integral keeps the motor at full voltage past the setpoint.
double overshoot_after_stall(AntiWindup mode) {
  PiSettings settings = default_settings();
  settings.anti_windup = mode;
  PiLoop loop(kPeriod, settings);
  test::VelocityPlant plant(kPeriod);
  constexpr double kSetpoint = 3.0;
  plant.set_load(4.0);  // needs 32 V to hold 3 rad/s, more than the 24 V limit
  run(loop, plant, kSetpoint, kTicksPerSecond);
  EXPECT_TRUE(loop.saturated());
  EXPECT_LT(plant.velocity(), 1.5);
  plant.set_load(0.0);
  const double peak = run(loop, plant, kSetpoint, 3 * kTicksPerSecond);
  EXPECT_NEAR(plant.velocity(), kSetpoint, 1e-3) << "mode " << static_cast<int>(mode);
  return peak - kSetpoint;
}

TEST(PiLoop, AntiWindupCutsTheOvershootAfterSaturation) {
  const double wound_up = overshoot_after_stall(AntiWindup::kNone);
  const double back_calculation = overshoot_after_stall(AntiWindup::kBackCalculation);
  const double conditional = overshoot_after_stall(AntiWindup::kConditional);
  EXPECT_GT(wound_up, 1.5);  // the plain integrator drives the joint to near its top speed
  EXPECT_LT(back_calculation, 0.25 * wound_up);
  EXPECT_LT(conditional, 0.25 * wound_up);
}

TEST(PiLoop, ConditionalIntegrationFreezesOnlyWhileTheErrorPushesOutward) {
  PiSettings settings = default_settings();
  settings.anti_windup = AntiWindup::kConditional;
  PiLoop loop(kPeriod, settings);
  // Kp·e = 20 V: the integral grows until the sum passes 24 V, then stops.
  for (int i = 0; i < 50; ++i) loop.update(2.0, 0.0);
  const double frozen = loop.integral();
  loop.update(2.0, 0.0);
  EXPECT_TRUE(loop.saturated());
  EXPECT_EQ(loop.integral(), frozen);
  EXPECT_GT(frozen, 4.0);
  // A tighter clamp keeps it saturated while the error turns inward: now it integrates again.
  settings.output_limit = 2.0;
  loop.set_settings(settings);
  loop.update(-0.1, 0.0);
  EXPECT_TRUE(loop.saturated());
  EXPECT_DOUBLE_EQ(loop.integral(), frozen + settings.ki * -0.1 * kPeriod);
}

TEST(PiLoop, BackCalculationSettlesWithoutRingingAtTheLargestTrackingGain) {
  PiSettings settings = default_settings();
  settings.tracking_gain = kPiParams[kTrackingGain].max_value;  // Kt·dt = 4
  PiLoop loop(kPeriod, settings);
  // Held at a constant error of 3 rad/s: Kp·e = 30 V, over the 24 V limit.
  double previous_excess = 0.0;
  for (int i = 0; i < 50; ++i) {
    loop.update(3.0, 0.0);
    const double excess = settings.kp * 3.0 + loop.integral() - settings.output_limit;
    if (i > 0) {
      EXPECT_GE(excess, 0.0) << "tick " << i;
      EXPECT_LE(excess, previous_excess + 1e-12) << "tick " << i;
    }
    previous_excess = excess;
  }
  // In equilibrium the tracking drain matches the integration: excess·step = Ki·e·dt.
  const double step = -std::expm1(-settings.tracking_gain * kPeriod);
  EXPECT_NEAR(previous_excess, settings.ki * 3.0 * kPeriod / step, 1e-9);
}

// Tracking a velocity ramp leaves a constant error, the hard case for a bumpless change: a PI
// with the integral stored unscaled would jump by ΔKi/Ki·I, and a plain Kp change by ΔKp·e.
TEST(PiLoop, GainChangeMidRunKeepsTheOutputContinuous) {
  PiLoop loop(kPeriod, default_settings());
  test::VelocityPlant plant(kPeriod);
  plant.set_load(0.5);
  constexpr double kAcceleration = 1.0;  // rad/s²
  double setpoint = 0.0;
  double output = 0.0;
  double largest_tick_change = 0.0;
  const auto tick = [&] {
    setpoint += kAcceleration * kPeriod;
    const double next = loop.update(setpoint, plant.velocity());
    const double change = std::abs(next - output);
    output = next;
    plant.step(output);
    return change;
  };
  for (int i = 0; i < kTicksPerSecond; ++i) tick();
  for (int i = 0; i < 10; ++i) largest_tick_change = std::max(largest_tick_change, tick());
  const double error = setpoint - plant.velocity();
  ASSERT_GT(error, 0.005);
  ASSERT_FALSE(loop.saturated());

  PiSettings changed = default_settings();
  changed.kp *= 2.0;
  changed.ki *= 3.0;
  loop.set_settings(changed);
  const double change_at_switch = tick();
  // A naive switch would jump by ΔKp·e; the bumpless one moves no more than the ramp does.
  ASSERT_GT(std::abs((changed.kp - default_settings().kp) * error), 20.0 * largest_tick_change);
  EXPECT_LE(change_at_switch, 1.5 * largest_tick_change);
}

TEST(PiLoop, ResetClearsIntegralAndHeldOutput) {
  PiLoop loop(kPeriod, default_settings());
  for (int i = 0; i < 100; ++i) loop.update(1.0, 0.5);
  ASSERT_NE(loop.integral(), 0.0);
  loop.reset();
  EXPECT_EQ(loop.integral(), 0.0);
  EXPECT_EQ(loop.output(), 0.0);
  EXPECT_FALSE(loop.saturated());
  // The first tick after a reset is purely proportional.
  EXPECT_DOUBLE_EQ(loop.update(1.0, 0.5), default_settings().kp * 0.5);
}

// A non-finite input must not leave the motor on the last voltage (issue 12: a knee held -2.2 V
// for 7.8 s while its velocity estimate was NaN): the output is 0 V until inputs are finite.
TEST(PiLoop, NonFiniteInputGivesZeroVoltsAndIsCounted) {
  PiLoop loop(kPeriod, default_settings());
  PiLoop twin(kPeriod, default_settings());  // sees the same finite inputs only
  for (int i = 0; i < 20; ++i) {
    loop.update(1.0, 0.2);
    twin.update(1.0, 0.2);
  }
  ASSERT_NE(loop.output(), 0.0);
  const double integral = loop.integral();
  EXPECT_EQ(loop.update(std::numeric_limits<double>::quiet_NaN(), 0.2), 0.0);
  EXPECT_EQ(loop.output(), 0.0);
  EXPECT_EQ(loop.update(1.0, std::numeric_limits<double>::infinity()), 0.0);
  EXPECT_EQ(loop.update(-std::numeric_limits<double>::infinity(), 0.2), 0.0);
  EXPECT_FALSE(loop.saturated());
  EXPECT_EQ(loop.integral(), integral);
  EXPECT_EQ(loop.non_finite_inputs(), 3u);
  EXPECT_EQ(twin.non_finite_inputs(), 0u);
  // Once inputs are finite again the loop carries on as if the bad ticks never happened.
  EXPECT_EQ(loop.update(1.0, 0.3), twin.update(1.0, 0.3));
  EXPECT_NE(loop.output(), 0.0);
}

// The plugin adapter checks every configure against the declarations (controller_plugin.hpp).
std::string declared_problem(const std::array<double, kPiParams.size()>& values) {
  char err[160] = {};
  return jointd::plugin::declared_param_problem("pi", kPiParams, values.data(), err, sizeof err)
             ? err
             : "";
}

TEST(PiParams, DefaultsPassTheirOwnDeclarations) {
  EXPECT_EQ(declared_problem(kDefaultValues), "");
}

TEST(PiParams, TheFirstRefusedValueIsNamed) {
  const auto values = kDefaultValues;
  auto out_of_range = values;
  out_of_range[kKi] = -1.0;
  EXPECT_EQ(declared_problem(out_of_range), "pi.ki: -1 is outside [0, 2000] V/rad");
  auto not_finite = values;
  not_finite[kOutputLimit] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_EQ(declared_problem(not_finite), "pi.output_limit: nan is not a finite number");
  auto fractional_choice = values;
  fractional_choice[kAntiWindup] = 0.5;
  EXPECT_EQ(declared_problem(fractional_choice), "pi.anti_windup: 0.5 is not a whole number");
}

// That each choice's name matches its enumerator is a static_assert in pi_params.hpp.
TEST(PiParams, AnAntiWindupChoiceSelectsItsMode) {
  auto values = kDefaultValues;
  values[kAntiWindup] = 1.0;
  EXPECT_EQ(pi_settings_from(values).anti_windup, AntiWindup::kConditional);
  values[kAntiWindup] = 2.0;
  EXPECT_EQ(pi_settings_from(values).anti_windup, AntiWindup::kNone);
}

}  // namespace
}  // namespace jointd::pi
