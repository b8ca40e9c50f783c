// Runs the jointd binary (JOINTD_BINARY) in lockstep on a config and returns its --report JSON:
// the tests that judge the daemon on the simulated robot through its command line, as CI and the
// experiments run it.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "daemon_process.hpp"

namespace jointd::test {

// `extra` goes on the command line after the run's own arguments (e.g. {"--plugin-dir", DIR}).
inline nlohmann::json run_jointd(const std::filesystem::path& config, double duration_s,
                                 std::vector<std::string> extra = {}) {
  static int counter = 0;
  const std::string stem =
      "jointd-run-" + std::to_string(::getpid()) + "-" + std::to_string(counter++);
  const auto report = std::filesystem::temp_directory_path() / (stem + ".json");
  std::vector<std::string> args{
      "--config",    config.string(), "--lockstep", "--duration",   std::to_string(duration_s),
      "--log-level", "warn",          "--report",   report.string()};
  args.insert(args.end(), extra.begin(), extra.end());
  DaemonProcess jointd(std::move(args), std::filesystem::temp_directory_path() / (stem + ".log"));
  const Outcome outcome = jointd.wait();
  std::filesystem::remove(jointd.log_path());
  EXPECT_EQ(outcome.exit_code, 0) << config.string() << ":\n" << outcome.output;
  std::ifstream in(report);
  if (!in) {
    ADD_FAILURE() << "no report from jointd on " << config.string();
    return nlohmann::json::object();
  }
  nlohmann::json json = nlohmann::json::parse(in);
  std::filesystem::remove(report);
  return json;
}

inline const nlohmann::json& joint_result(const nlohmann::json& report, const std::string& joint) {
  static const nlohmann::json none = nlohmann::json::object();
  for (const auto& j : report["joints"]) {
    if (j["name"] == joint) return j;
  }
  ADD_FAILURE() << "no joint " << joint << " in the report";
  return none;
}

// Steady-state RMS error of a joint, degrees.
inline double steady_rms(const nlohmann::json& report, const std::string& joint) {
  const nlohmann::json& j = joint_result(report, joint);
  return j.contains("steady_rms_deg") ? j["steady_rms_deg"].get<double>() : 0.0;
}

}  // namespace jointd::test
