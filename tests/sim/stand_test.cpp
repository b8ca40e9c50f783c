// Acceptance: under a PD hold of the paper's crouch the robot stands for 20 s with the pelvis
// height steady within 2 cm and its tilt under 5 degrees.
#include <gtest/gtest.h>

#include <algorithm>

#include "sim_rig.hpp"

namespace jointd::sim::test {
namespace {

TEST(GurooStand, HoldsThePaperCrouchFor20Seconds) {
  SimRig rig([](YAML::Node& hal) {
    YAML::Node posture = hal["sim"]["initial_posture"];
    for (const char* side : {"l_", "r_"}) {
      posture[std::string(side) + "hip_pitch"] = 22 * kDegree;
      posture[std::string(side) + "knee_pitch"] = 35 * kDegree;
      posture[std::string(side) + "ankle_pitch"] = 16 * kDegree;
    }
  });
  const std::vector<double> crouch = rig.crouch();
  rig.arm();
  double lowest = rig.frame().base.height, highest = lowest, steepest = rig.tilt();
  const int periods = static_cast<int>(20.0 / rig.backend().period());
  for (int k = 0; k < periods; ++k) {
    rig.hold(crouch);
    rig.tick();
    lowest = std::min(lowest, rig.frame().base.height);
    highest = std::max(highest, rig.frame().base.height);
    steepest = std::max(steepest, rig.tilt());
  }
  std::cout << "crouch hold, 20 s: pelvis height " << lowest << ".." << highest << " m (range "
            << (highest - lowest) * 1000 << " mm), largest tilt " << steepest / kDegree << " deg\n";
  EXPECT_NEAR(rig.backend().time(), 20.0, 1e-9);
  EXPECT_LT(highest - lowest, 0.02);
  EXPECT_LT(steepest, 5 * kDegree);
  const std::size_t knee = rig.joint("l_knee_pitch");
  EXPECT_NEAR(rig.frame().joints[knee].position, 35 * kDegree, 2 * kDegree);
}

TEST(GurooStand, FallsWhenDisarmed) {
  SimRig rig;
  for (int k = 0; k < 500; ++k) rig.tick();  // 2 s with every drive off
  EXPECT_LT(rig.frame().base.height, 0.5);
}

}  // namespace
}  // namespace jointd::sim::test
