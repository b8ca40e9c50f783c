// Acceptance: the payload event (the paper's 5 kg lifted in the arms) raises the knee's load. The
// arms hang as configured, so the load sits behind the crouched knees and adds to their moment (a
// load held far forward would shift it the other way: docs/guroo-model.md).
#include <gtest/gtest.h>

#include "sim_rig.hpp"

namespace jointd::sim::test {
namespace {

TEST(GurooPayload, FiveKilogramsInTheArmsLoadTheKnees) {
  SimRig rig([](YAML::Node& hal) {
    hal["sim"]["events"] = YAML::Load(
        "[{at: 2.0, type: payload, mass: 5.0, links: [l_forearm, r_forearm], point: [0, 0, "
        "-0.2]}]");
  });
  const std::vector<double> crouch = rig.crouch();
  const std::size_t knee = rig.joint("l_knee_pitch");
  const double robot = rig.backend().total_mass();
  rig.arm();
  double torque_before = 0, torque_after = 0, current_before = 0, current_after = 0;
  for (int k = 0; k < 1000; ++k) {  // 4 s: settle in the crouch, lift at 2 s, settle again
    rig.hold(crouch);
    rig.tick();
    const double t = rig.backend().time();
    if (t > 1.5 && t <= 2.0) {
      torque_before += rig.backend().actuator_torque(knee) / 125;
      current_before += rig.frame().joints[knee].current / 125;
    } else if (t > 3.5) {
      torque_after += rig.backend().actuator_torque(knee) / 125;
      current_after += rig.frame().joints[knee].current / 125;
    }
  }
  std::cout << "left knee: " << torque_before << " N·m, " << current_before << " A without the "
            << "payload; " << torque_after << " N·m, " << current_after << " A with it\n";
  EXPECT_NEAR(rig.backend().total_mass(), robot + 5.0, 1e-9);
  // The knee holds the body against flexing (negative torque); the load asks for more of it.
  EXPECT_LT(torque_before, 0);
  EXPECT_LT(torque_after, 1.15 * torque_before);
  EXPECT_LT(current_after, 1.15 * current_before);
  EXPECT_LT(rig.tilt(), 10 * kDegree);  // still standing
}

}  // namespace
}  // namespace jointd::sim::test
