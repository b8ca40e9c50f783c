// The HAL's [RT] calls on the sim and mujoco backends allocate nothing, payload events and the
// feet's noisy, delayed load cells included.
#include <gtest/gtest.h>

#include <jointd/sim/mujoco_backend.hpp>

#include "allocation_counter.hpp"
#include "sim_rig.hpp"

namespace jointd::sim::test {
namespace {

class SimAllocation : public ::testing::TestWithParam<bool> {};

TEST_P(SimAllocation, ReadWriteAdvanceAllocateNothing) {
  SimRig rig(
      [](YAML::Node& hal) {
        hal["sim"]["can"]["frame_loss_probability"] = 0.05;
        hal["sim"]["foot_sensors"] = YAML::Load("{noise_n: 1, offset_n: 2, delay_ticks: 2}");
        hal["sim"]["events"] = YAML::Load(
            "[{at: 0.1, type: payload, mass: 5, links: [l_forearm, r_forearm], point: [0, 0, "
            "-0.2]},"
            " {at: 0.2, type: push, link: pelvis, force: [20, 0, 0], duration: 0.1},"
            " {at: 0.3, type: friction, static: 0.5, dynamic: 0.4}]");
      },
      GetParam() ? make_mujoco_backend() : make_sim_backend());
  const std::vector<double> crouch = rig.crouch();
  rig.arm();
  jointd::test::AllocationScope scope;
  for (int k = 0; k < 125; ++k) {
    rig.hold(crouch);
    rig.tick();
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_GT(rig.backend().total_mass(), 39.0);   // the payload did arrive
  EXPECT_GT(rig.frame().feet[0].force[0], 0.0);  // and the feet were read
}

INSTANTIATE_TEST_SUITE_P(Engines, SimAllocation, ::testing::Bool(),
                         [](const auto& info) { return info.param ? "mujoco" : "simbody"; });

}  // namespace
}  // namespace jointd::sim::test
