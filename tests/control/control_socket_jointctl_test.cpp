// jointctl against a running jointd (mock backend, real time): it speaks the protocol with its
// exit codes; a stage slow on purpose is counted over its budget, shown (jointctl stats) and
// logged at a bounded rate; `jointctl watch` redraws its table in place on a terminal.
#include <gtest/gtest.h>
#include <signal.h>

#include <chrono>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "control_socket_support.hpp"

namespace {

using namespace jointd::test;

TEST(ControlSocket, JointctlSpeaksTheProtocolWithItsExitCodes) {
  TempDir dir;
  Daemon daemon(dir, dir.config());
  ASSERT_TRUE(connect(dir.socket()));
  const fs::path s = dir.socket();
  const auto expect = [&](const std::string& args, int code, const std::string& words) {
    return expect_jointctl(s, args, code, words);
  };
  expect("joints", 0, "knee               dc_motor  board 0 ch 0  stack [fam, pi]  learning on");
  expect("get knee fam.alpha", 0, "knee fam.alpha = 0.05");
  expect("set knee fam.alpha 0.1", 0, "knee fam.alpha = 0.1 (was 0.05), in effect from tick");
  expect("set legs kp 15", 0, "hip pi.kp = 15 (was 20)");
  expect("set knee fam.alpha 50", 1, "fam.alpha: 50 is outside [0, 10]");
  expect("set knee fam.update_rule sometimes", 1, "is not one of every_active, weighted, max_only");
  expect("set knee fam.alpha", 2, "VALUE is required");
  expect("frobnicate", 2, "'frobnicate' is not a command; the commands:");
  expect("status", 2, "'status' is not a command (did you mean 'stats'?); the commands:");
  expect("daemon stop", 2, "  stop       controlled stop: ramp down, save tables, exit");
  expect("", 2, "a command is needed; the commands:");
  expect("get kne fam.alpha", 1, "no joint or group \"kne\" (did you mean 'knee'?)");
  expect("get knee fam.alhpa", 1, "(did you mean 'fam.alpha'?)");
  expect("learning knee frozen", 0, "knee learning frozen");
  expect("params hip", 0, "hip pi.output_limit = 12 V");
  expect("stats", 0, "board 1: online armed");
  expect("fam save", 0, "knee fam: done at tick");
  expect("tables save --motion crouch", 0, "knee fam: done at tick");
  expect("tables save --motion crouhc", 1, "(did you mean 'crouch'?)");
  EXPECT_TRUE(fs::exists(dir.table()));
  expect("fam load knee", 0, "knee fam: done at tick");
  expect("tables reset", 0, "knee fam: done at tick");
  // Piped: a header of the columns with their units, then a line per cycle.
  const std::string watched = expect("watch --cycles 1", 0,
                                     "motion cycle time_s drives margin_mm knee_deg hip_deg "
                                     "elbow_deg\ncrouch ");
  EXPECT_NE(watched.find(" armed - "), std::string::npos) << watched;
  expect("motion stop", 0, "motion stop requested");
  expect("call methods", 0, "\"params.set\"");
  expect("call stats '{\"x\": 1}'", 1, "unknown parameter \"x\"");
  expect("call stats 'not json'", 2, "PARAMS must be a JSON object");
  const Outcome json = run_jointctl(s, "--json stats");
  EXPECT_EQ(json.exit_code, 0);
  EXPECT_TRUE(Json::parse(json.output)["running"].get<bool>()) << json.output;
  EXPECT_EQ(run_jointctl(dir.path() / "nowhere.sock", "stats").exit_code, 3);
  expect("stop", 0, "jointd stops");
  EXPECT_EQ(daemon.wait().exit_code, 0);
  expect("stats", 3, "cannot connect");
}

// The entry of `name` in a stage_timing list (stages or controllers); null when there is none.
Json timed(const Json& list, const std::string& name) {
  for (const Json& entry : list) {
    if (entry["name"] == name) return entry;
  }
  return nullptr;
}

std::vector<std::string> lines_with(const std::string& text, const std::string& words) {
  std::vector<std::string> found;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.find(words) != line.npos) found.push_back(line);
  }
  return found;
}

// A stage slow on purpose: the test plugin `slow` in the hip's stack spins 300 us an update,
// against a controller budget of 100 us. stats, jointctl and the report show its figures, each
// of its ticks is counted over budget, and the log says so at most once every 5 s.
TEST(ControlSocket, ASlowStageIsCountedShownAndLoggedAtABoundedRate) {
  TempDir dir;
  const fs::path report = dir.path() / "report.json";
  const auto started = std::chrono::steady_clock::now();
  Daemon daemon(
      dir,
      dir.config("  stage_timing: {controller_us: 100}\n",
                 "joints: {settings: {hip: {stack: [slow, pi], slow: {busy_us: 300}}}}\n"),
      {"--plugin-dir", JOINTD_SLOW_PLUGIN_DIR, "--report", report.string()});
  auto client = connect(dir.socket());
  ASSERT_TRUE(client);
  wait_for_time(*client, 1.0);
  const Json stats = result_of(client->call("stats"));
  const Json slow = timed(stats["stage_timing"]["controllers"], "slow");
  ASSERT_FALSE(slow.is_null()) << stats["stage_timing"];
  EXPECT_EQ(slow["rate"], "trajectory");
  EXPECT_EQ(slow["instances"], 1);
  EXPECT_EQ(slow["budget_us"], 100.0);
  EXPECT_GT(slow["samples"].get<std::uint64_t>(), 40u);
  EXPECT_EQ(slow["over_budget"], slow["samples"]);
  EXPECT_GE(slow["p50_us"].get<double>(), 300.0 * 15 / 16) << "truncated to its bucket";
  ASSERT_EQ(slow["joints"].size(), 1u);
  EXPECT_EQ(slow["joints"][0]["joint"], "hip");
  EXPECT_EQ(slow["joints"][0]["samples"], slow["samples"]) << "its one instance ran every time";
  EXPECT_GE(slow["joints"][0]["p50_us"].get<double>(), 300.0 * 15 / 16);
  EXPECT_EQ(slow["joints"][0]["over_budget"], 0) << "an instance has no budget of its own";
  const Json pi = timed(stats["stage_timing"]["controllers"], "pi");
  ASSERT_FALSE(pi.is_null());
  EXPECT_EQ(pi["instances"], 2);
  ASSERT_EQ(pi["joints"].size(), 2u);
  for (const Json& instance : pi["joints"]) {
    EXPECT_GT(instance["samples"].get<std::uint64_t>(), 0u) << instance;
    EXPECT_LE(instance["samples"].get<std::uint64_t>(), pi["samples"].get<std::uint64_t>());
    EXPECT_LE(instance["max_us"].get<double>(), pi["max_us"].get<double>()) << instance;
  }
  const Json tick = timed(stats["stage_timing"]["stages"], "tick");
  EXPECT_GE(tick["max_us"].get<double>(), 300.0) << "the slow stage is in its ticks";
  const Outcome shown = run_jointctl(dir.socket(), "stats");
  EXPECT_NE(shown.output.find("slow (1 x, trajectory rate)"), std::string::npos) << shown.output;
  EXPECT_NE(shown.output.find("\n    hip "), std::string::npos) << "its instance on the hip";
  EXPECT_NE(shown.output.find("  tick "), std::string::npos) << shown.output;

  // Past the first 5 s of serving: a warning is due.
  wait_for_time(*client, 6.5);
  client.reset();
  daemon.signal(SIGTERM);
  const Outcome out = daemon.wait();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ASSERT_EQ(out.exit_code, 0) << out.output;
  const std::vector<std::string> warnings =
      lines_with(out.output, "stages over budget in the last");
  EXPECT_GE(warnings.size(), 1u) << out.output;
  EXPECT_LE(static_cast<double>(warnings.size()), wall_s / 5) << out.output;
  for (const std::string& line : warnings) {
    EXPECT_NE(line.find(" slow "), std::string::npos) << line;
    EXPECT_NE(line.find("(budget 100 us, longest "), std::string::npos) << line;
  }

  const Json run = Json::parse(std::ifstream(report));
  const Json reported = timed(run["stage_timing"]["controllers"], "slow");
  ASSERT_FALSE(reported.is_null()) << run["stage_timing"];
  EXPECT_EQ(reported["over_budget"], reported["samples"]);
  EXPECT_EQ(reported["samples"], timed(run["stage_timing"]["stages"], "trajectory")["samples"])
      << "the hip's slow stage ran in every trajectory tick";
  EXPECT_GT(reported["samples"].get<std::uint64_t>(), slow["samples"].get<std::uint64_t>());
  EXPECT_EQ(reported["joints"][0]["samples"], reported["samples"]);
  EXPECT_EQ(timed(run["stage_timing"]["stages"], "read")["samples"], run["ticks"]);
}

// `jointctl watch` on a real terminal, tmux's 100 columns: the table is drawn over itself each
// cycle (one on the screen after two cycles), every line within the 100 columns.
// The screen of `jointctl watch --cycles N` run on a real terminal, tmux's 100 columns, once it
// ended ("" if it did not within 20 s).
std::string watch_on_terminal(const fs::path& socket, int cycles) {
  static int sessions = 0;
  // A tmux server of the test's own.
  const std::string server =
      "-L jointd-watch-" + std::to_string(::getpid()) + "-" + std::to_string(sessions++);
  shell("tmux " + server + " new-session -d -s watch -x 100 -y 30 '" + JOINTCTL_BINARY +
        " --socket " + socket.string() + " watch --cycles " + std::to_string(cycles) +
        "; echo watched; sleep 60'");
  std::string screen;
  const auto give_up = std::chrono::steady_clock::now() + 20s;
  while (screen.find("watched") == std::string::npos &&
         std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(200ms);
    screen = shell("tmux " + server + " capture-pane -p -t watch");
  }
  shell("tmux " + server + " kill-server");
  return screen.find("watched") == std::string::npos ? std::string() : screen;
}

std::size_t count_of(const std::string& text, const std::string& words) {
  std::size_t count = 0;
  for (std::size_t at = 0; (at = text.find(words, at)) != std::string::npos; ++at) ++count;
  return count;
}

TEST(ControlSocket, JointctlWatchRedrawsItsTableInPlaceOnATerminal) {
  TempDir dir;
  Daemon daemon(dir, dir.config());
  ASSERT_TRUE(connect(dir.socket()));
  const std::string screen = watch_on_terminal(dir.socket(), 2);
  ASSERT_FALSE(screen.empty()) << "watch did not end";
  EXPECT_EQ(count_of(screen, "motion crouch  cycle "), 1u) << "redrawn in place:\n" << screen;
  EXPECT_NE(screen.find("drives armed  balance margin - mm"), std::string::npos) << screen;
  EXPECT_NE(screen.find("RMS tracking error of the cycle per joint [deg]"), std::string::npos);
  EXPECT_NE(screen.find("  knee"), std::string::npos) << screen;
  std::istringstream lines(screen);
  for (std::string line; std::getline(lines, line);) EXPECT_LE(line.size(), 100u) << line;
}

// A motion switch while `jointctl watch` runs, piped and on a terminal: each motion's cycles are
// counted from 0, as the daemon counts them, and the watch says where the count starts again and
// why; on the terminal that line stays above the table redrawn in place.
TEST(ControlSocket, JointctlWatchSaysWhereAMotionSwitchStartsTheCountAgain) {
  TempDir dir;
  const fs::path second =
      fs::path(JOINTD_SOURCE_DIR) / "tests/daemon/configs/mock_crouch_motion.yaml";
  Daemon daemon(dir, dir.config("", "motion: {motions: {again: {file: " + second.string() +
                                        "}}, run: crouch}\n"));
  auto client = connect(dir.socket());
  ASSERT_TRUE(client);
  Outcome watched;
  std::string screen;
  std::thread watch([&] { watched = run_jointctl(dir.socket(), "watch --cycles 2"); });
  std::thread terminal([&] { screen = watch_on_terminal(dir.socket(), 2); });
  wait_for_time(*client, 0.7);  // past the settle, in crouch's cycle 0
  EXPECT_EQ(result_of(client->call("motion.start", {{"name", "again"}}))["motion"], "again");
  watch.join();
  terminal.join();
  EXPECT_EQ(watched.exit_code, 0) << watched.output;
  const std::string note =
      "\n# motion switch: crouch -> again after crouch's cycle 0; again's cycles count from 0\n"
      "again 0 ";
  EXPECT_NE(watched.output.find("\ncrouch 0 "), std::string::npos) << watched.output;
  EXPECT_NE(watched.output.find(note), std::string::npos) << watched.output;
  ASSERT_FALSE(screen.empty()) << "watch did not end";
  EXPECT_EQ(count_of(screen,
                     "motion switch: crouch -> again after crouch's cycle 0; again's "
                     "cycles count from 0\nmotion again  cycle 0 "),
            1u)
      << screen;
  EXPECT_EQ(count_of(screen, "motion crouch  cycle "), 0u) << "redrawn over:\n" << screen;
}

}  // namespace
