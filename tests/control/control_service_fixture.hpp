// The control service's tests' shared set-up: the methods against the real control loop (mock
// backend, FAM and PI plugins) in-process, ticked by the test (LocalDaemon), in a folder of the
// test's own for the learned tables, and the helpers that read an answer.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <jointd/learned_state.hpp>

#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "control_mock.hpp"
#include "local_daemon.hpp"
#include "test_folder.hpp"

namespace jointd::test {

using control::Json;

constexpr std::size_t kSettleTicks = 125;

class TempDir {
 public:
  TempDir() {
    path_ = test::test_folder("jointd-control");
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline const Json& result_of(const Json& response) {
  EXPECT_TRUE(response.contains("result")) << response;
  return response.contains("result") ? response["result"] : response;
}

inline int error_code(const Json& response) {
  EXPECT_TRUE(response.contains("error")) << response;
  return response.contains("error") ? response["error"]["code"].get<int>() : 0;
}

inline std::string error_text(const Json& response) {
  return response.contains("error") ? response["error"]["message"].get<std::string>() : "";
}

class ControlService : public ::testing::Test {
 protected:
  ControlService() : daemon_(kConfig, JOINTD_PLUGIN_BUILD_DIR, dir_.path()) {}

  core::ControllerInstance& fam() { return *daemon_.loop().joints()[0].trajectory_stages[0]; }
  core::ControllerInstance& pi(std::size_t joint) {
    return *daemon_.loop().joints()[joint].velocity_stage;
  }
  double value(const char* joints, const char* param) {
    const Json got = daemon_.call("params.get", {{"joints", joints}, {"param", param}});
    return result_of(got)["params"][0]["value"].get<double>();
  }
  // The knee's FAM table as its learner exports it.
  std::vector<std::byte> knee_table() {
    const auto call = daemon_.tables().gateway().start(tables::LearnerCall::Kind::kExport,
                                                       tables::LearnerRef{0, 0}, 0);
    while (!call->poll()) daemon_.tick(1);
    EXPECT_TRUE(call->ok()) << call->error();
    return {call->state().begin(), call->state().end()};
  }
  static std::vector<double> cells_of(const std::vector<std::byte>& blob) {
    std::vector<double> cells((blob.size() - sizeof(learned::Header)) / sizeof(double));
    std::memcpy(cells.data(), blob.data() + sizeof(learned::Header), cells.size() * sizeof(double));
    return cells;
  }
  // Corrections of the knee in the telemetry rows since the last call.
  std::vector<double> knee_corrections() {
    std::vector<double> corrections;
    daemon_.loop().telemetry().drain(
        [&](const core::TelemetryRow& row) { corrections.push_back(row.joints[0].correction); });
    return corrections;
  }

  TempDir dir_;
  LocalDaemon daemon_;
};

}  // namespace jointd::test
