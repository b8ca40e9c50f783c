// The feet's load cells (hal.sim.foot_sensors): a cell per contact sphere reading its normal force.
// Standing still the cells of both feet carry the robot's weight; offset, noise, saturation and
// delay act as configured on the ideal readings, and never on the motion.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "sim_rig.hpp"

namespace jointd::sim::test {
namespace {

constexpr double kGravity = 9.81;  // hal.sim.gravity of the shipped config

double total_force(const hal::StateFrame& frame, std::span<const hal::FootInfo> feet) {
  double sum = 0;
  for (std::size_t f = 0; f < feet.size(); ++f) {
    for (std::size_t c = 0; c < feet[f].cells; ++c) sum += frame.feet[f].force[c];
  }
  return sum;
}

// Two rigs driven alike, one with the ideal sensor and one as `sensors` sets it, for `seconds`
// under a PD hold of the initial posture; `each` sees both frames every period.
void side_by_side(const std::function<void(YAML::Node&)>& sensors, double seconds,
                  const std::function<void(SimRig& ideal, SimRig& real)>& each) {
  SimRig ideal;
  SimRig real([&](YAML::Node& hal) {
    YAML::Node node = hal["sim"]["foot_sensors"];
    sensors(node);
  });
  std::vector<double> posture(ideal.frame().joints.size());
  for (std::size_t j = 0; j < posture.size(); ++j) posture[j] = ideal.backend().joint_angle(j);
  ideal.arm();
  real.arm();
  const int periods = static_cast<int>(seconds / ideal.backend().period());
  for (int k = 0; k < periods; ++k) {
    ideal.hold(posture);
    real.hold(posture);
    ideal.tick();
    real.tick();
    each(ideal, real);
  }
}

TEST(FootSensors, EachFootLinkHasACellUnderEverySphere) {
  SimRig rig;
  const auto feet = rig.backend().feet();
  ASSERT_EQ(feet.size(), 2u);
  EXPECT_EQ(feet[0].name, "l_foot");
  EXPECT_EQ(feet[0].link, "l_foot");
  EXPECT_EQ(feet[1].name, "r_foot");
  for (const hal::FootInfo& foot : feet) {
    ASSERT_EQ(foot.cells, 4u);
    EXPECT_EQ(foot.cell_limit, 5000.0);
    // The URDF's spheres: 1 cm at (0.11 or -0.05, ±0.04, -0.06); the cell at the lowest point.
    const std::array<std::array<double, 3>, 4> expected{
        {{0.11, 0.04, -0.07}, {0.11, -0.04, -0.07}, {-0.05, 0.04, -0.07}, {-0.05, -0.04, -0.07}}};
    for (std::size_t c = 0; c < 4; ++c) {
      for (std::size_t a = 0; a < 3; ++a) {
        EXPECT_NEAR(foot.cell_position[c][a], expected[c][a], 1e-12) << c << " " << a;
      }
    }
  }
  ASSERT_EQ(rig.frame().feet.size(), 2u);
  EXPECT_TRUE(rig.frame().feet[0].valid);
  EXPECT_TRUE(rig.frame().feet[1].valid);
}

TEST(FootSensors, StandingStillBothFeetCarryTheWeight) {
  SimRig rig;
  std::vector<double> posture(rig.frame().joints.size());
  for (std::size_t j = 0; j < posture.size(); ++j) posture[j] = rig.backend().joint_angle(j);
  rig.arm();
  const double weight = rig.backend().total_mass() * kGravity;
  const int settle = static_cast<int>(3.0 / rig.backend().period());
  const int measured = static_cast<int>(1.0 / rig.backend().period());
  double worst = 0, left = 0, right = 0;
  for (int k = 0; k < settle + measured; ++k) {
    rig.hold(posture);
    rig.tick();
    if (k < settle) continue;
    const double sum = total_force(rig.frame(), rig.backend().feet());
    worst = std::max(worst, std::abs(sum - weight) / weight);
    for (std::size_t c = 0; c < 4; ++c) {
      left += rig.frame().feet[0].force[c] / measured;
      right += rig.frame().feet[1].force[c] / measured;
    }
  }
  std::cout << "standing still, 1 s after 3 s: weight " << weight << " N ("
            << rig.backend().total_mass() << " kg), feet " << left << " + " << right << " = "
            << left + right << " N on average, largest deviation " << 100 * worst << " %\n";
  EXPECT_LT(worst, 0.01);
  // Symmetric robot, symmetric posture: each foot carries about half.
  EXPECT_NEAR(left / (left + right), 0.5, 0.05);
}

TEST(FootSensors, OffsetAndSaturationActOnTheIdealReading) {
  double clipped = 0;
  side_by_side(
      [](YAML::Node& sensors) {
        sensors["offset_n"] = 4.0;
        sensors["saturation_n"] = 40.0;
      },
      1.0,
      [&](SimRig& ideal, SimRig& real) {
        for (std::size_t f = 0; f < 2; ++f) {
          for (std::size_t c = 0; c < 4; ++c) {
            const double truth = ideal.frame().feet[f].force[c];
            ASSERT_EQ(real.frame().feet[f].force[c], std::clamp(truth + 4.0, 0.0, 40.0));
            if (truth + 4.0 > 40.0) ++clipped;
          }
        }
        // The sensors only read: the motion is the same.
        for (std::size_t j = 0; j < ideal.frame().joints.size(); ++j) {
          ASSERT_EQ(real.backend().joint_angle(j), ideal.backend().joint_angle(j));
        }
      });
  EXPECT_GT(clipped, 0);  // the robot's ~43 N per cell do saturate at 40 N
}

TEST(FootSensors, NoiseIsGaussianWithTheConfiguredSigmaAndSeeded) {
  double sum = 0, squares = 0;
  int samples = 0;
  std::vector<double> first_run;
  side_by_side([](YAML::Node& sensors) { sensors["noise_n"] = 2.0; }, 2.0,
               [&](SimRig& ideal, SimRig& real) {
                 for (std::size_t f = 0; f < 2; ++f) {
                   for (std::size_t c = 0; c < 4; ++c) {
                     const double error =
                         real.frame().feet[f].force[c] - ideal.frame().feet[f].force[c];
                     first_run.push_back(real.frame().feet[f].force[c]);
                     if (ideal.frame().feet[f].force[c] < 10) continue;  // away from the clamp at 0
                     sum += error;
                     squares += error * error;
                     ++samples;
                   }
                 }
                 for (std::size_t j = 0; j < ideal.frame().joints.size(); ++j) {
                   ASSERT_EQ(real.backend().joint_angle(j), ideal.backend().joint_angle(j));
                 }
               });
  ASSERT_GT(samples, 2000);
  const double mean = sum / samples;
  const double sigma = std::sqrt(squares / samples - mean * mean);
  std::cout << "noise_n 2: measured mean " << mean << " N, sigma " << sigma << " N over " << samples
            << " readings\n";
  EXPECT_NEAR(mean, 0.0, 0.1);
  EXPECT_NEAR(sigma, 2.0, 0.1);

  std::size_t at = 0;
  side_by_side([](YAML::Node& sensors) { sensors["noise_n"] = 2.0; }, 2.0,
               [&](SimRig&, SimRig& real) {
                 for (std::size_t f = 0; f < 2; ++f) {
                   for (std::size_t c = 0; c < 4; ++c) {
                     ASSERT_EQ(real.frame().feet[f].force[c], first_run[at++]);
                   }
                 }
               });
}

TEST(FootSensors, DelayedReadingsArriveThatManyPeriodsLate) {
  std::vector<std::array<double, 8>> ideal_history, real_history;
  side_by_side([](YAML::Node& sensors) { sensors["delay_ticks"] = 3; }, 0.5,
               [&](SimRig& ideal, SimRig& real) {
                 std::array<double, 8> a{}, b{};
                 for (std::size_t c = 0; c < 4; ++c) {
                   a[c] = ideal.frame().feet[0].force[c];
                   a[4 + c] = ideal.frame().feet[1].force[c];
                   b[c] = real.frame().feet[0].force[c];
                   b[4 + c] = real.frame().feet[1].force[c];
                 }
                 ideal_history.push_back(a);
                 real_history.push_back(b);
               });
  for (std::size_t k = 3; k < ideal_history.size(); ++k) {
    ASSERT_EQ(real_history[k], ideal_history[k - 3]) << k;
  }
  EXPECT_NE(ideal_history[3], ideal_history[0]);  // the forces do change: the delay shows
}

}  // namespace
}  // namespace jointd::sim::test
