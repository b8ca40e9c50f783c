// The actuator and contact laws alone: the motor's operating points from its data, and every
// derivative the implicit step relies on against a finite difference.
#include <gtest/gtest.h>

#include "actuators.hpp"
#include "contact.hpp"

namespace jointd::sim {
namespace {

// The shipped motor (config/hal/guroo.yaml).
const MotorParameters kMotor{48.0, 0.0445, 1.45, 156, 0.72, 6.4e-6, 6.0, 0.05, 0.3, 0.02};

TEST(DcMotor, MeetsTheRatedPoint) {
  // 2 A gives 10 N·m at the joint; at 5.3 rad/s that takes 2.9 V + 36.8 V of back-EMF.
  const double volts = 2.0 * kMotor.resistance + kMotor.torque_constant * kMotor.gear_ratio * 5.3;
  const ActuatorOutput out = dc_motor(kMotor, volts, true, 5.3);
  EXPECT_NEAR(out.current, 2.0, 1e-12);
  EXPECT_NEAR(out.torque, 10.0 - 0.05 * 5.3 - 0.3, 0.01);  // less friction
  EXPECT_NEAR(reflected_inertia(kMotor), 0.156, 0.001);
}

TEST(DcMotor, SaturatesAtSupplyAndCurrentLimit) {
  EXPECT_EQ(dc_motor(kMotor, 100.0, true, 0.0).current, 6.0);
  const double free_speed = kMotor.supply_voltage / (kMotor.torque_constant * kMotor.gear_ratio);
  EXPECT_NEAR(dc_motor(kMotor, 100.0, true, free_speed).current, 0.0, 1e-12);
  const ActuatorOutput off = dc_motor(kMotor, 24.0, false, 1.0);
  EXPECT_EQ(off.current, 0.0);
  EXPECT_NEAR(off.torque, -0.05 - 0.3 * std::tanh(50.0), 1e-12);
}

template <class Law>
double slope(Law law, double x, double step) {
  return (law(x + step) - law(x - step)) / (2 * step);
}

TEST(Derivatives, MatchFiniteDifferences) {
  for (double v : {-2.0, -0.01, 0.0, 0.005, 1.0}) {
    const double damping = dc_motor(kMotor, 5.0, true, v).damping;
    EXPECT_NEAR(damping,
                -slope([](double x) { return dc_motor(kMotor, 5.0, true, x).torque; }, v, 1e-7),
                1e-4 * damping)
        << "motor at " << v;
  }
  const ServoParameters servo_data{30, 0.5, 6, 0.01, 1.5};
  const ActuatorOutput s = servo(servo_data, 0.1, true, 0.05, 0.2);
  EXPECT_NEAR(
      s.stiffness,
      -slope([&](double q) { return servo(servo_data, 0.1, true, q, 0.2).torque; }, 0.05, 1e-7),
      1e-6);
  EXPECT_NEAR(
      s.damping,
      -slope([&](double v) { return servo(servo_data, 0.1, true, 0.05, v).torque; }, 0.2, 1e-7),
      1e-6);

  const ContactParameters floor{0, 5e7, 2.0, 0.9, 0.8, 0.01};
  const Vec3 velocity{0.002, 0, -0.01};
  const ContactForce c = sphere_on_floor(floor, 0.01, 3e-4, velocity);
  EXPECT_NEAR(c.normal_stiffness,
              slope([&](double x) { return sphere_on_floor(floor, 0.01, x, velocity).force[2]; },
                    3e-4, 1e-9),
              1e-5 * c.normal_stiffness);
  EXPECT_NEAR(c.normal_damping,
              -slope(
                  [&](double vz) {
                    return sphere_on_floor(floor, 0.01, 3e-4, {0.002, 0, vz}).force[2];
                  },
                  -0.01, 1e-7),
              1e-5 * c.normal_damping);
  EXPECT_NEAR(c.force[0], -c.slip_damping * velocity[0], 1e-12);
}

TEST(Contact, StribeckFrictionAndNoPull) {
  const ContactParameters floor{0, 5e7, 2.0, 0.9, 0.8, 0.01};
  const double normal = sphere_on_floor(floor, 0.01, 3e-4, {0, 0, 0}).force[2];
  EXPECT_NEAR(normal, 4.0 / 3.0 * 5e7 * 0.1 * std::pow(3e-4, 1.5), 1e-9);
  EXPECT_NEAR(sphere_on_floor(floor, 0.01, 3e-4, {0.01, 0, 0}).force[0], -0.9 * normal, 1e-9);
  EXPECT_NEAR(sphere_on_floor(floor, 0.01, 3e-4, {1.0, 0, 0}).force[0], -0.8 * normal,
              0.001 * normal);
  EXPECT_EQ(sphere_on_floor(floor, 0.01, 3e-4, {0, 0, 10.0}).force[2], 0.0);  // separating fast
  EXPECT_EQ(sphere_on_floor(floor, 0.01, -1e-4, {0, 0, 0}).force[2], 0.0);    // not touching
}

TEST(JointStop, ActsOnlyPastTheLimit) {
  const JointStopParameters stop{2000, 20};
  EXPECT_EQ(joint_stop(stop, 0, 2, 1.0, 5.0).torque, 0.0);
  EXPECT_NEAR(joint_stop(stop, 0, 2, 2.01, 0.0).torque, -20.0, 1e-9);
  EXPECT_NEAR(joint_stop(stop, 0, 2, -0.01, -1.0).torque, 20.0 + 20.0, 1e-9);
}

}  // namespace
}  // namespace jointd::sim
