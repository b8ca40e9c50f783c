// Acceptance: the configured sensor delay and command latency shift what the daemon measures by
// exactly that many periods. Without gravity a pinned robot at rest stays exactly at rest until
// its first command acts, so a later start is the same run, shifted, bit for bit.
#include <gtest/gtest.h>

#include <cstring>

#include "sim_rig.hpp"

namespace jointd::sim::test {
namespace {

struct Reading {
  double position, velocity, current;
  bool operator==(const Reading& other) const {
    return std::memcmp(this, &other, sizeof(Reading)) == 0;
  }
};

// `periods` of open-loop commands (a voltage pattern on the knees and hips, a servo target step)
// on the weightless pinned robot; every joint's reading each period.
std::vector<std::vector<Reading>> run(int sensor_delay, int command_latency, int periods) {
  SimRig rig([&](YAML::Node& hal) {
    YAML::Node sim = hal["sim"];
    sim["fixed_base"] = true;
    sim["base_height"] = 1.5;
    sim["gravity"] = 0.0;
    // Every joint at 0, where an encoder reads exactly the truth, so a servo armed to hold its
    // measured position holds still.
    sim["initial_posture"] = YAML::Node(YAML::NodeType::Map);
    sim["can"]["sensor_delay_ticks"] = sensor_delay;
    sim["can"]["command_latency_ticks"] = command_latency;
  });
  rig.arm();
  std::vector<std::vector<Reading>> readings;
  const std::size_t knee = rig.joint("l_knee_pitch"), hip = rig.joint("r_hip_pitch");
  const std::size_t elbow = rig.joint("l_elbow_pitch");
  for (int k = 0; k < periods; ++k) {
    rig.commands()[knee] = k < 40 ? 6.0 : -3.0;
    rig.commands()[hip] = 2.0 * std::sin(0.1 * k);
    rig.commands()[elbow] = k < 20 ? 0.0 : 0.5;
    rig.tick();
    std::vector<Reading> now;
    for (const hal::JointState& joint : rig.frame().joints) {
      now.push_back({joint.position, joint.velocity, joint.current});
    }
    readings.push_back(std::move(now));
  }
  return readings;
}

// The first period whose reading of the left knee's current is not zero.
int first_current(const std::vector<std::vector<Reading>>& readings) {
  for (std::size_t k = 0; k < readings.size(); ++k) {
    if (readings[k][3].current != 0) return static_cast<int>(k);
  }
  return -1;
}

TEST(CanDelays, SensorDelayShiftsEveryReadingByItsTicks) {
  const auto prompt = run(0, 0, 120);
  const auto late = run(3, 0, 120);
  for (int k = 3; k < 120; ++k) EXPECT_EQ(late[k], prompt[k - 3]) << "period " << k;
  EXPECT_EQ(first_current(prompt), 0);  // written before the first advance, measured after it
  EXPECT_EQ(first_current(late), 3);
}

TEST(CanDelays, CommandLatencyShiftsTheResponseByItsTicks) {
  const auto prompt = run(0, 0, 120);
  const auto late = run(0, 2, 120);
  for (int k = 0; k < 2; ++k) EXPECT_EQ(late[k], late[0]) << "nothing has acted yet, period " << k;
  for (int k = 2; k < 120; ++k) EXPECT_EQ(late[k], prompt[k - 2]) << "period " << k;
  EXPECT_EQ(first_current(late), 2);
}

TEST(CanDelays, BothAddUp) {
  const auto prompt = run(0, 0, 100);
  const auto late = run(2, 3, 100);
  for (int k = 5; k < 100; ++k) EXPECT_EQ(late[k], prompt[k - 5]) << "period " << k;
}

}  // namespace
}  // namespace jointd::sim::test
