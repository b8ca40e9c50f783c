// The daemon on the Simbody GuRoo in lockstep: the crouch tracks with [pi] alone, FAM on the knees
// brings their steady-state error below that, and the robot stands throughout; FAM on MuJoCo too.
#include <gtest/gtest.h>

#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "jointd_run.hpp"

namespace {

const std::filesystem::path kSource = JOINTD_SOURCE_DIR;

// 2 s settle + 12 cycles of 8 s.
nlohmann::json run_crouch(const std::filesystem::path& config) {
  return jointd::test::run_jointd(config, 98);
}

using jointd::test::steady_rms;

TEST(SimCrouch, FamOnTheKneesLowersTheirSteadyStateErrorBelowPiAlone) {
  const auto pi = run_crouch(kSource / "config/guroo-crouch.yaml");
  const auto fam = run_crouch(kSource / "tests/daemon/configs/guroo_fam_knees.yaml");
  ASSERT_EQ(pi["cycles"], 12);
  ASSERT_EQ(fam["cycles"], 12);
  EXPECT_FALSE(pi["fell"].get<bool>());
  EXPECT_FALSE(fam["fell"].get<bool>());
  for (const char* joint : {"l_knee_pitch", "r_knee_pitch", "l_hip_pitch", "l_ankle_pitch"}) {
    // Bounded tracking with the velocity loop alone: a few degrees at most over the crouch.
    EXPECT_GT(steady_rms(pi, joint), 0.0) << joint;
    EXPECT_LT(steady_rms(pi, joint), 5.0) << joint;
  }
  for (const char* knee : {"l_knee_pitch", "r_knee_pitch"}) {
    EXPECT_LT(steady_rms(fam, knee), 0.8 * steady_rms(pi, knee))
        << knee << ": pi " << steady_rms(pi, knee) << " deg, fam " << steady_rms(fam, knee);
  }
}

// The same crouch and FAM on MuJoCo (config/hal/mujoco.yaml): the learning lowers the knees' error
// on the other engine too, and the robot stands.
TEST(MujocoCrouch, FamOnTheKneesLearnsAndTheRobotStands) {
  const auto fam = run_crouch(kSource / "tests/daemon/configs/guroo_fam_knees_mujoco.yaml");
  ASSERT_EQ(fam["cycles"], 12);
  EXPECT_FALSE(fam["fell"].get<bool>());
  for (const auto& joint : fam["joints"]) {
    const std::string name = joint["name"];
    if (name != "l_knee_pitch" && name != "r_knee_pitch") continue;
    const double first = joint["cycle_rms_deg"].front().get<double>();
    EXPECT_GT(first, 1.0) << name << ": PI alone lags the crouch by degrees";
    EXPECT_LT(steady_rms(fam, name), 0.8 * first)
        << name << ": first cycle " << first << " deg, steady " << steady_rms(fam, name);
  }
}

}  // namespace
