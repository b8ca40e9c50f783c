// Encoder noise (hal.sim.sensors.encoder_noise_deg): Gaussian with the configured σ on top of the
// quantised counts, from the backend's seeded generator; at 0 the readings are the counts exactly.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "board_firmware.hpp"

namespace jointd::sim {
namespace {

const std::vector<hal::JointInfo> kJoints{
    {"knee", hal::ActuatorKind::kDcMotor, 0, 0, 24.0, -3.0, 3.0},
    {"elbow", hal::ActuatorKind::kServo, 1, 0, 2.0, 0.0, 2.0},
};

constexpr double kDegree = std::numbers::pi / 180;
const double kCount = 2 * std::numbers::pi / (500 * 4 * 156);  // rad per encoder count
constexpr int kSamples = 20000;

// The knee's and the elbow's readings over kSamples periods of a slow ramp (so the counts change).
struct Readings {
  std::vector<double> knee, elbow, knee_velocity;
};

Readings sample(double noise_deg, std::uint64_t seed) {
  const SensorParameters sensors{500, 0.5, 0.01, 0.005, noise_deg * kDegree};
  BoardFirmware firmware{kJoints, 2, sensors, CanParameters{}, 156, 0.004, seed};
  firmware.start(std::vector<double>{0.0, 0.5}, std::vector<double>{0.0, 0.0});
  std::vector<hal::JointState> joints(2);
  std::vector<hal::BoardHealth> boards(2);
  hal::StateFrame frame{0, joints, boards, {}, {}};
  Readings readings;
  for (int k = 0; k < kSamples; ++k) {
    const double knee = 0.37 * kCount * k;
    firmware.sample(std::vector<double>{knee, 0.5137}, std::vector<double>{0.0, 0.0});
    firmware.read(frame);
    readings.knee.push_back(frame.joints[0].position);
    readings.elbow.push_back(frame.joints[1].position);
    readings.knee_velocity.push_back(frame.joints[0].velocity);
  }
  return readings;
}

TEST(EncoderNoise, ZeroLeavesTheQuantisedCountsExactly) {
  const Readings readings = sample(0, 3);
  for (std::size_t k = 0; k < readings.knee.size(); ++k) {
    const double counts = readings.knee[k] / kCount;
    ASSERT_NEAR(counts, std::round(counts), 1e-6) << k;  // a whole count
    const double truth = 0.37 * kCount * static_cast<double>(k);
    ASSERT_LE(readings.knee[k], truth + 1e-12) << k;  // the count below the true angle
    ASSERT_GT(readings.knee[k], truth - kCount - 1e-12) << k;
  }
}

TEST(EncoderNoise, StandardDeviationIsTheConfiguredOne) {
  const Readings clean = sample(0, 3);
  for (const double sigma_deg : {0.01, 0.1}) {
    const Readings noisy = sample(sigma_deg, 3);
    double sum = 0, squares = 0;
    for (std::size_t k = 0; k < clean.knee.size(); ++k) {
      const double noise = noisy.knee[k] - clean.knee[k];
      sum += noise;
      squares += noise * noise;
    }
    const double mean = sum / kSamples;
    const double sigma = std::sqrt(squares / kSamples - mean * mean);
    // 20000 samples: the estimate's own spread is 0.5 % of σ, the mean's 0.7 % of σ.
    EXPECT_NEAR(sigma, sigma_deg * kDegree, 0.03 * sigma_deg * kDegree) << sigma_deg;
    EXPECT_NEAR(mean, 0.0, 0.05 * sigma_deg * kDegree) << sigma_deg;
    // Encoders only: the servo's potentiometer and the count-based velocity are untouched.
    EXPECT_EQ(noisy.elbow, clean.elbow);
    EXPECT_EQ(noisy.knee_velocity, clean.knee_velocity);
  }
}

TEST(EncoderNoise, SameSeedSameReadingsAnotherSeedOthers) {
  EXPECT_EQ(sample(0.01, 7).knee, sample(0.01, 7).knee);
  EXPECT_NE(sample(0.01, 7).knee, sample(0.01, 8).knee);
}

}  // namespace
}  // namespace jointd::sim
