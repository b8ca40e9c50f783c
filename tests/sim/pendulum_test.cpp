// Acceptance: with the pelvis pinned and every drive off, friction and stops removed, the legs are
// two free triple pendulums (torso and arms rest upright and hanging, in equilibrium); the step
// must conserve their energy. The method is first order: the error is bounded and halves with the
// step (docs/performance.md has the figures, the whole robot tumbling included).
#include <gtest/gtest.h>

#include <algorithm>

#include "sim_rig.hpp"

namespace jointd::sim::test {
namespace {

TEST(GurooPendulum, ConservesEnergyUnactuated) {
  SimRig rig([](YAML::Node& hal) {
    YAML::Node sim = hal["sim"];
    sim["fixed_base"] = true;
    sim["base_height"] = 1.5;
    sim["motor"]["viscous_friction"] = 0.0;
    sim["motor"]["coulomb_friction"] = 0.0;
    sim["joint_stop"]["stiffness"] = 0.0;
    sim["joint_stop"]["damping"] = 0.0;
    YAML::Node posture = sim["initial_posture"] = YAML::Node(YAML::NodeType::Map);
    posture["l_hip_pitch"] = 0.5;
    posture["l_hip_roll"] = 0.3;
    posture["l_knee_pitch"] = 0.8;
    posture["l_ankle_pitch"] = 0.3;
    posture["r_hip_pitch"] = -0.4;
    posture["r_knee_pitch"] = 0.5;
    posture["r_ankle_roll"] = 0.2;
  });
  const double start = rig.backend().mechanical_energy().total();
  double largest_change = 0, largest_kinetic = 0;
  for (int k = 0; k < 1250; ++k) {  // 5 s
    rig.tick();
    const MechanicalEnergy energy = rig.backend().mechanical_energy();
    largest_change = std::max(largest_change, std::abs(energy.total() - start));
    largest_kinetic = std::max(largest_kinetic, energy.kinetic);
  }
  std::cout << "pendulum, 5 s: kinetic energy up to " << largest_kinetic
            << " J, total energy within " << largest_change << " J of the start\n";
  EXPECT_GT(largest_kinetic, 2.0);  // the legs swung
  EXPECT_LT(largest_change, 0.01 * largest_kinetic);
}

}  // namespace
}  // namespace jointd::sim::test
