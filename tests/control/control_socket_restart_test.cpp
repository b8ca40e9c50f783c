// A running jointd stopped and started again: the learned tables survive a restart; a kill -9
// during a save never leaves a corrupt table; after a kill -9 the next start waits, disarmed,
// until `jointctl arm` and `jointctl motion start`.
#include <gtest/gtest.h>
#include <signal.h>

#include <jointd/learned_state.hpp>
#include <jointd/persist/atomic_file.hpp>

#include <array>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <random>
#include <string>
#include <vector>

#include "control_socket_support.hpp"

namespace {

using namespace jointd::test;

std::vector<double> table_cells(const fs::path& file) {
  const std::vector<std::byte> blob = jointd::persist::read_file(file);
  std::vector<double> cells((blob.size() - sizeof(jointd::learned::Header)) / sizeof(double));
  std::memcpy(cells.data(), blob.data() + sizeof(jointd::learned::Header),
              cells.size() * sizeof(double));
  return cells;
}

TEST(ControlSocket, RestartingTheDaemonRestoresTheLearnedTables) {
  TempDir dir;
  const auto run = [&](const std::string& rest, const char* duration) {
    const fs::path report = dir.path() / "report.json";
    Daemon daemon(dir, dir.config("", rest),
                  {"--lockstep", "--duration", duration, "--report", report.string()});
    const Outcome out = daemon.wait();
    EXPECT_EQ(out.exit_code, 0) << out.output;
    return std::make_pair(out.output, Json::parse(std::ifstream(report)));
  };
  // A FAM that helps on the mock plant: no actuator delay to compensate, a brisk rate.
  const auto [first_log, first] =
      run("joints:\n  settings:\n    knee: {fam: {alpha: 0.2, actuator_delay_ticks: 0}}\n",
          "20.5");  // learns for ten cycles, saves at the stop
  ASSERT_TRUE(fs::exists(dir.table())) << first_log;
  const std::vector<double> learned = table_cells(dir.table());

  // Learning off: what it starts with is what it saves at its stop.
  const auto [second_log, second] =
      run("joints:\n  settings:\n    knee: {fam: {alpha: 0, actuator_delay_ticks: 0}}\n", "4.5");
  EXPECT_NE(second_log.find("learned table loaded (warm start)"), std::string::npos) << second_log;
  EXPECT_EQ(table_cells(dir.table()), learned);
  // The restored table tracks from its first whole cycle (cycle 0 holds the settling) as the
  // learned run did at its end, not as a fresh start.
  const double fresh = first["joints"][0]["cycle_rms_deg"][1];
  const double learned_end = first["joints"][0]["cycle_rms_deg"].back();
  const double restored = second["joints"][0]["cycle_rms_deg"][1];
  EXPECT_LT(restored, 0.7 * fresh);
  std::printf(
      "knee RMS of cycle 1: %.3f deg fresh, %.3f deg restored (%.3f deg after ten cycles "
      "of learning)\n",
      fresh, restored, learned_end);
}

bool temp_file_in(const fs::path& dir) {
  std::error_code error;
  for (fs::directory_iterator it(dir, error); !error && it != fs::directory_iterator();
       it.increment(error)) {
    if (it->path().filename().string().starts_with(".knee.fam.table.tmp-")) return true;
  }
  return false;
}

TEST(ControlSocket, KillNineDuringASaveNeverLeavesACorruptTable) {
  TempDir dir;
  // A 368 kB table saved back to back.
  const fs::path config =
      dir.config("  save_period_s: 0.001\n",
                 "joints:\n  settings:\n    knee: {fam: {phase_sets: 360, error_sets: 128}}\n");
  const jointd::learned::Shape shape{{360, 128, 0, 0}, {1.0, 0.1, 0, 0}};
  std::mt19937 random(42);
  std::uniform_int_distribution<int> delay_ms(0, 100);
  int kills_mid_save = 0;
  constexpr int kKills = 12;
  for (int kill = 0; kill < kKills; ++kill) {
    Daemon daemon(dir, config);
    while (!fs::exists(dir.table())) std::this_thread::sleep_for(1ms);
    if (kill % 2 == 0) {
      // The moment a save's temporary file appears: between its creation and its rename.
      const auto give_up = std::chrono::steady_clock::now() + 5s;
      while (!temp_file_in(dir.table().parent_path()) &&
             std::chrono::steady_clock::now() < give_up) {
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(random)));
    }
    daemon.signal(SIGKILL);
    EXPECT_EQ(daemon.wait().exit_code, 128 + SIGKILL);
    kills_mid_save += temp_file_in(dir.table().parent_path()) ? 1 : 0;

    const std::vector<std::byte> blob = jointd::persist::read_file(dir.table());
    std::vector<double> cells(shape.cell_count());
    std::uint64_t updates = 0;
    std::array<char, 256> why{};
    EXPECT_TRUE(jointd::learned::check_sealed(blob, why) &&
                jointd::learned::read_blob(blob, "fam", "knee", shape, cells, updates, why))
        << "after kill " << kill << ": " << why.data();
  }
  std::printf("%d of %d kills landed in the middle of a save\n", kills_mid_save, kKills);
  EXPECT_GT(kills_mid_save, 0);

  // The next start clears what the interrupted saves left and loads the table.
  Daemon daemon(dir, config, {"--lockstep", "--duration", "0.1"});
  const Outcome out = daemon.wait();
  EXPECT_EQ(out.exit_code, 0) << out.output;
  EXPECT_NE(out.output.find("learned table loaded (warm start)"), std::string::npos) << out.output;
  EXPECT_FALSE(temp_file_in(dir.table().parent_path()));
}

TEST(ControlSocket, AfterAKillNineTheNextStartWaitsForJointctlArmAndMotionStart) {
  TempDir dir;
  const fs::path marker = dir.state() / "jointd.running";
  {
    Daemon crashed(dir, dir.config());
    auto client = connect(dir.socket());
    ASSERT_TRUE(client);
    // Answered once the loop runs (the socket listens earlier, before the drives arm).
    EXPECT_EQ(result_of(client->call("stats"))["drives"], "armed") << "motion.start auto";
    EXPECT_TRUE(fs::exists(marker)) << "written at start";
    crashed.signal(SIGKILL);
    EXPECT_EQ(crashed.wait().exit_code, 128 + SIGKILL);
  }
  EXPECT_TRUE(fs::exists(marker)) << "nothing removed it";

  Daemon daemon(dir, dir.config());
  auto client = connect(dir.socket());
  ASSERT_TRUE(client);
  const fs::path s = dir.socket();
  const auto expect = [&](const std::string& args, int code, const std::string& words) {
    return expect_jointctl(s, args, code, words);
  };
  wait_for_time(*client, 1.0);  // longer than the motion's 0.5 s settle
  Json stats = result_of(client->call("stats"));
  EXPECT_EQ(stats["drives"], "disarmed");
  EXPECT_TRUE(stats["motion_waiting"].get<bool>());
  EXPECT_FALSE(stats["motion_running"].get<bool>());
  expect("stats", 0, "drives disarmed  motion waiting");
  expect("motion start", 1, "the drives are disarmed: arm them first");
  expect("arm", 0, "drives armed; the motion waits for `jointctl motion start`");
  expect("motion start", 0, "motion start requested");
  stats = stats_when(*client, [](const Json& st) { return st["motion_running"].get<bool>(); });
  EXPECT_TRUE(stats["motion_running"].get<bool>()) << stats;
  expect("disarm", 0, "drives disarmed; the motion waits");
  stats = result_of(client->call("stats"));
  EXPECT_EQ(stats["drives"], "disarmed");
  EXPECT_TRUE(stats["motion_waiting"].get<bool>());
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait().exit_code, 0);
  EXPECT_FALSE(fs::exists(marker)) << "an orderly stop removes it";
}

}  // namespace
