// The learning supervisor on the simulated GuRoo, through the jointd binary. A divergence is
// injected into a converged learner: the ILC, warm-started from tables it learned, runs at
// learning gain 4 — four times its hard limit, which only a test build of the plugin lifts — with
// a rate limit five times the default. Without the supervisor the robot falls; with it each
// divergence is rolled back while the error is still a fraction of a degree, the joints end frozen
// on their best tables, and the robot stands. The supervisor's per-joint rules and its balance
// guard are tested apart: each alone stops the divergence, the guard's hold with the slow-down
// turning the diverging learner into a slower one that learns on.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "jointd_run.hpp"

namespace {

namespace fs = std::filesystem;
const fs::path kSource = JOINTD_SOURCE_DIR;
constexpr double kSettle = 2;
constexpr double kPeriod = 8;

class SupervisorOnTheRobot : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("jointd-supervisor-" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  // The ILC default on the crouch, tables kept in `state`, with `yaml` merged over it.
  fs::path config(const std::string& name, const fs::path& state, const std::string& yaml) {
    fs::path file = dir_ / (name + ".yaml");
    std::ofstream(file) << "include: " << (kSource / "config/experiments/ilc-crouch.yaml").string()
                        << "\ndaemon: {state_dir: " << state.string() << "}\n"
                        << yaml << "\n";
    return file;
  }
  fs::path copy_of(const fs::path& state, const std::string& name) {
    fs::path copy = dir_ / name;
    fs::copy(state, copy, fs::copy_options::recursive);
    return copy;
  }

  fs::path dir_;
};

double largest_cycle_rms(const nlohmann::json& report, const std::string& joint) {
  const auto& cycles = jointd::test::joint_result(report, joint)["cycle_rms_deg"];
  double largest = 0;
  for (const auto& rms : cycles) largest = std::max(largest, rms.get<double>());
  return largest;
}

TEST_F(SupervisorOnTheRobot, AnInjectedDivergenceIsRolledBackBeforeTheRobotFalls) {
  const fs::path learned = dir_ / "learned";
  const auto learning =
      jointd::test::run_jointd(config("learn", learned, ""), kSettle + 10 * kPeriod);
  ASSERT_FALSE(learning["fell"].get<bool>());
  const double knee_learned = jointd::test::steady_rms(learning, "l_knee_pitch");
  ASSERT_LT(knee_learned, 0.3) << "the ILC learns the crouch first";

  const std::string injected =
      "joints: {settings: {learning: {ilc: {learning_gain: 4, rate_limit: 0.1}}}}\n";
  const std::vector<std::string> unlimited_plugin{"--plugin-dir", JOINTD_UNLIMITED_PLUGIN_DIR};
  const double duration = kSettle + 16 * kPeriod;
  const auto unguarded = jointd::test::run_jointd(
      config("unguarded", copy_of(learned, "unguarded"), injected + "supervisor: {enabled: false}"),
      duration, unlimited_plugin);
  const auto guarded = jointd::test::run_jointd(
      config("guarded", copy_of(learned, "guarded"),
             injected + "supervisor: {enabled: true}\nbalance: {guard: {enabled: false}}"),
      duration, unlimited_plugin);

  EXPECT_TRUE(unguarded["fell"].get<bool>())
      << "the injection diverges: unguarded, the robot falls";
  EXPECT_GT(largest_cycle_rms(unguarded, "l_knee_pitch"), 10.0);

  EXPECT_FALSE(guarded["fell"].get<bool>());
  EXPECT_GE(guarded["supervisor"]["rollbacks"].get<int>(), 6) << "three per knee at least";
  const auto& frozen = guarded["supervisor"]["frozen_joints"];
  for (const char* knee : {"l_knee_pitch", "r_knee_pitch"}) {
    EXPECT_NE(std::find(frozen.begin(), frozen.end(), knee), frozen.end())
        << knee << " ends frozen after repeated divergence";
    EXPECT_LT(largest_cycle_rms(guarded, knee), 1.5) << knee << " is rolled back early";
    EXPECT_LT(jointd::test::steady_rms(guarded, knee), 1.5 * knee_learned)
        << knee << " ends on its best table";
  }
  // Each roll-back is followed by a trial cycle of the restored table, learning paused.
  const auto& knee_frozen =
      jointd::test::joint_result(guarded, "l_knee_pitch")["cycle_learning_frozen"];
  EXPECT_GE(std::count(knee_frozen.begin(), knee_frozen.end(), true), 4);
}

double smallest_margin_mm(const nlohmann::json& report, std::size_t from_cycle) {
  const auto& cycles = report["balance"]["cycles"];
  double smallest = 1e9;
  for (std::size_t c = from_cycle; c < cycles.size(); ++c)
    smallest = std::min(smallest, cycles[c]["min_margin_mm"].get<double>());
  return smallest;
}

// The same divergence with the supervisor's per-joint rules out of the way (no roll-back on a
// rise, no error or tilt guard): the balance guard alone sees the margin shrink cycle over cycle
// and holds the learners on their best tables while the robot still has most of its margin. With
// the slow-down (ilc-default.yaml's) the learners are released at 1/16 of their rate and learn on
// without a second hold (measured: the knee from 0.063 deg in the first cycle to a steady 0.022);
// without it the second hold is final (0.055).
TEST_F(SupervisorOnTheRobot, TheBalanceGuardAloneStopsAnInjectedDivergence) {
  const fs::path learned = dir_ / "learned";
  const auto learning =
      jointd::test::run_jointd(config("learn", learned, ""), kSettle + 10 * kPeriod);
  ASSERT_FALSE(learning["fell"].get<bool>());
  const std::string injected =
      "joints: {settings: {learning: {ilc: {learning_gain: 4, rate_limit: 0.1}}}}\n"
      "supervisor: {enabled: true, rises_to_roll_back: 100, max_error_deg: 180, max_tilt_deg: "
      "90}\n";
  const std::vector<std::string> unlimited_plugin{"--plugin-dir", JOINTD_UNLIMITED_PLUGIN_DIR};
  const double duration = kSettle + 16 * kPeriod;
  const auto unguarded =
      jointd::test::run_jointd(config("unguarded", copy_of(learned, "unguarded"),
                                      injected + "balance: {guard: {enabled: false}}"),
                               duration, unlimited_plugin);
  const auto guarded = jointd::test::run_jointd(
      config("guarded", copy_of(learned, "guarded"), injected), duration, unlimited_plugin);

  EXPECT_TRUE(unguarded["fell"].get<bool>()) << "nothing else stops it";
  EXPECT_EQ(unguarded["supervisor"]["rollbacks"].get<int>(), 0);
  EXPECT_FALSE(guarded["fell"].get<bool>());
  EXPECT_GE(guarded["supervisor"]["balance_trend_holds"].get<int>(), 1);
  EXPECT_EQ(guarded["supervisor"]["rollbacks"].get<int>(), 0) << "the guard's holds, not rises";
  const double reference = learning["balance"]["cycles"].back()["min_margin_mm"].get<double>();
  EXPECT_GT(smallest_margin_mm(guarded, 0), 0.5 * reference) << "held with margin left";
  EXPECT_LT(largest_cycle_rms(guarded, "l_knee_pitch"), 1.5);
  EXPECT_EQ(guarded["supervisor"]["balance_trend_holds"].get<int>(), 1) << "slower, not held again";
  EXPECT_EQ(guarded["supervisor"]["balance_releases"].get<int>(), 1);
  EXPECT_GE(guarded["supervisor"]["slowdowns"].get<int>(), 6) << "every joint slowed";
  EXPECT_TRUE(guarded["supervisor"]["frozen_joints"].empty()) << "learning at the end";
  const double first = jointd::test::joint_result(guarded, "l_knee_pitch")["cycle_rms_deg"][0];
  EXPECT_LT(jointd::test::steady_rms(guarded, "l_knee_pitch"), 0.5 * first)
      << "learned on, below the table it started from";
}

}  // namespace
