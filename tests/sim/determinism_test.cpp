// Acceptance: the same config and seed give bit-identical runs, lost frames and pushes included.
#include <gtest/gtest.h>

#include <cstring>

#include "sim_rig.hpp"

namespace jointd::sim::test {
namespace {

void lossy_and_pushed(YAML::Node& hal, int seed) {
  hal["sim"]["seed"] = seed;
  hal["sim"]["can"]["frame_loss_probability"] = 0.1;
  hal["sim"]["events"] = YAML::Load(
      "[{at: 0.5, type: push, link: chest, force: [30, 10, 0], duration: 0.2},"
      " {at: 1.0, type: friction, static: 0.6, dynamic: 0.5}]");
}

// Everything the daemon would see over 1.5 s of a crouch hold, as bytes.
std::vector<unsigned char> run(int seed) {
  SimRig rig([seed](YAML::Node& hal) { lossy_and_pushed(hal, seed); });
  const std::vector<double> crouch = rig.crouch();
  rig.arm();
  std::vector<unsigned char> bytes;
  auto keep = [&bytes](const auto& value) {
    const auto* first = reinterpret_cast<const unsigned char*>(&value);
    bytes.insert(bytes.end(), first, first + sizeof value);
  };
  for (int k = 0; k < 375; ++k) {
    rig.hold(crouch);
    rig.tick();
    for (const hal::JointState& joint : rig.frame().joints) {
      keep(joint.position);
      keep(joint.velocity);
      keep(joint.current);
      keep(joint.valid);
    }
    for (const hal::BoardHealth& board : rig.frame().boards) keep(board.frames_lost);
    keep(rig.frame().base.roll);
    keep(rig.frame().base.pitch);
    keep(rig.frame().base.height);
  }
  return bytes;
}

TEST(SimDeterminism, SameSeedSameRunBitForBit) {
  const auto first = run(7);
  const auto second = run(7);
  ASSERT_EQ(first.size(), second.size());
  EXPECT_EQ(std::memcmp(first.data(), second.data(), first.size()), 0);
}

TEST(SimDeterminism, AnotherSeedLosesOtherFrames) {
  EXPECT_NE(run(7), run(8));
}

}  // namespace
}  // namespace jointd::sim::test
