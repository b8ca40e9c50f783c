// The daemon runs the paper's crouch on the Simbody GuRoo in lockstep twice: directly on the `sim`
// backend, and through the board protocol (can_sim: host, codec, simulated boards driving the same
// plant). The protocol's scalings, its velocity estimate and its exchange must leave the tracking
// as it was: every leg joint's RMS error within 5 % of the direct run's.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

namespace {

const std::filesystem::path kSource = JOINTD_SOURCE_DIR;

nlohmann::json run_crouch(const std::filesystem::path& config, const std::string& name) {
  const auto report = std::filesystem::temp_directory_path() /
                      ("jointd-can-crouch-" + std::to_string(::getpid()) + "-" + name + ".json");
  // 2 s settle + 3 cycles of 8 s.
  const std::string command = std::string(JOINTD_BINARY) + " --config " + config.string() +
                              " --lockstep --duration 26 --log-level warn --report " +
                              report.string() + " > /dev/null";
  EXPECT_EQ(std::system(command.c_str()), 0) << command;
  nlohmann::json json = nlohmann::json::parse(std::ifstream(report));
  std::filesystem::remove(report);
  return json;
}

const nlohmann::json& joint(const nlohmann::json& report, const std::string& name) {
  for (const auto& j : report["joints"]) {
    if (j["name"] == name) return j;
  }
  throw std::runtime_error("no joint " + name);
}

TEST(SimCrouchOverCan, SameRmsAsTheDirectSimWithinFivePercent) {
  const auto direct = run_crouch(kSource / "config/guroo-crouch.yaml", "sim");
  const auto over_can = run_crouch(kSource / "tests/can/configs/guroo_can_sim_crouch.yaml", "can");
  ASSERT_EQ(direct["cycles"], 3);
  ASSERT_EQ(over_can["cycles"], 3);
  EXPECT_FALSE(over_can["fell"].get<bool>());
  // The host's counters reach the report: every exchange, no fault, no refused reading.
  EXPECT_EQ(direct["backend"], nlohmann::json::object()) << "the sim has no counters of its own";
  EXPECT_GE(over_can["backend"]["exchanges"].get<std::uint64_t>(), 26 * 250u);
  for (const char* key : {"late_replies", "duplicate_replies", "missing_readings",
                          "out_of_range_readings", "implausible_steps", "safe_entries"}) {
    EXPECT_EQ(over_can["backend"][key], 0) << key;
  }
  for (const char* name : {"l_hip_pitch", "l_knee_pitch", "l_ankle_pitch", "r_hip_pitch",
                           "r_knee_pitch", "r_ankle_pitch"}) {
    const double a = joint(direct, name)["rms_deg"].get<double>();
    const double b = joint(over_can, name)["rms_deg"].get<double>();
    std::printf("%-14s RMS direct %.4f deg, over CAN %.4f deg (%+.2f %%)\n", name, a, b,
                100 * (b / a - 1));
    EXPECT_GT(a, 0.0) << name;
    EXPECT_NEAR(b, a, 0.05 * a) << name;
  }
}

}  // namespace
