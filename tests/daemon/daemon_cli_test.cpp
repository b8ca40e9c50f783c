// The jointd executable from the outside: config mistakes give their location and exit 2, a bad
// plugin is refused by name, SIGTERM mid-run still writes a complete report, and a real-time run
// stops cleanly; a start after an unclean stop, or with motion.start on_request, leaves the drives
// disarmed and the motion waiting; an orderly stop disarms before it saves. Runs on the
// physics-free mock backend.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "daemon_process.hpp"
#include "test_folder.hpp"

namespace {

const std::filesystem::path kConfigs =
    std::filesystem::path(JOINTD_SOURCE_DIR) / "tests/daemon/configs";

using jointd::test::Outcome;

// jointd with `args`, its output in a temporary log file that goes once the run is read.
class Daemon : public jointd::test::DaemonProcess {
 public:
  explicit Daemon(std::vector<std::string> args)
      : DaemonProcess(std::move(args), std::filesystem::temp_directory_path() /
                                           ("jointd-cli-" + std::to_string(::getpid()) + "-" +
                                            std::to_string(counter_++) + ".log")) {}
  ~Daemon() { std::filesystem::remove(log_path()); }

 private:
  static inline int counter_ = 0;
};

Outcome run(std::vector<std::string> args) {
  return Daemon(std::move(args)).wait();
}

class TempDir {
 public:
  TempDir() {
    path_ = jointd::test::test_folder("jointd-cli");
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  std::filesystem::path write(const std::string& name, const std::string& text) const {
    std::ofstream(path_ / name) << text;
    return path_ / name;
  }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

// A config that includes the working mock config and overrides a part of it.
std::string including(const std::string& overrides) {
  return "include: " + (kConfigs / "mock_crouch.yaml").string() + "\n" + overrides;
}

struct Mistake {
  const char* name;
  std::string config;    // the file's text
  std::string location;  // "line:column" expected after the file name; "" for another file
  std::string message;   // expected in the output
};

void PrintTo(const Mistake& m, std::ostream* os) {
  *os << m.name;
}

class ConfigMistakes : public ::testing::TestWithParam<Mistake> {};

TEST_P(ConfigMistakes, AreReportedWithFileLineKeyAndExitTwo) {
  const Mistake& m = GetParam();
  TempDir dir;
  const auto file = dir.write("bad.yaml", m.config);
  const Outcome out = run({"--config", file.string(), "--lockstep", "--duration", "1"});
  EXPECT_EQ(out.exit_code, 2) << out.output;
  if (!m.location.empty()) {
    EXPECT_NE(out.output.find(file.string() + ":" + m.location + ": "), std::string::npos)
        << out.output;
  }
  EXPECT_NE(out.output.find(m.message), std::string::npos) << out.output;
}

INSTANTIATE_TEST_SUITE_P(
    Daemon, ConfigMistakes,
    ::testing::Values(
        Mistake{"UnknownSection", including("moton: {kind: crouch}\n"), "2:8",
                "moton: unknown key (did you mean 'motion'?) (expected one of: daemon, hal, "
                "motion, joints, supervisor, "
                "balance, setpoints)"},
        Mistake{"NotANumber", including("motion:\n  settle_s: fast\n"), "3:13",
                "motion.settle_s: expected a number in [0.02, 600], found 'fast'"},
        Mistake{"UnknownMotion", including("motion:\n  run: jump\n"), "3:8",
                "motion.run: 'jump' is not one of the motions (crouch)"},
        Mistake{"UnknownMotionStart", including("motion:\n  start: later\n"), "3:10",
                "motion.start: expected one of auto, on_request, found 'later'"},
        Mistake{"UnknownPlugin", including("joints:\n  settings:\n    knee: {stack: [famm, pi]}\n"),
                "4:20", "joints.settings.knee.stack[0]: cannot load controller plugin"},
        Mistake{"ParamOutOfRange",
                including("joints:\n  settings:\n    knee: {fam: {alpha: 50}}\n"), "4:25",
                "fam.alpha: 50 is outside [0, 10]"},
        Mistake{"UnknownParam", including("joints:\n  settings:\n    knee: {fam: {alpah: 0.1}}\n"),
                "4:25", "alpah"},
        Mistake{"UnknownJoint", including("motion:\n  limits: {kneee: {velocity_deg_s: 10}}\n"),
                "3:19",
                "motion.limits.kneee: 'kneee' is not a joint of the HAL config (did you mean "
                "'knee'?) (joints: knee, hip, elbow)"},
        Mistake{"MotionFileMissing", including("motion:\n  motions: {crouch: {file: no.yaml}}\n"),
                "3:28: motion.motions.crouch.file",
                "cannot read the motion file " +
                    (std::filesystem::temp_directory_path() / "jointd-cli-").string()},
        Mistake{"MotionFileMissingErrno",
                including("motion:\n  motions: {crouch: {file: no.yaml}}\n"), "",
                "/no.yaml: No such file or directory (ENOENT)"},
        Mistake{"VelocityLoopNotLast",
                including("joints:\n  settings:\n    knee: {stack: [pi, fam]}\n"), "4:24",
                "the 250 Hz velocity-loop controller must come last"},
        Mistake{"ControllerTwiceInAStack",
                including("joints:\n  settings:\n    knee: {stack: [fam, fam, pi]}\n"), "4:25",
                "fam is in joint knee's stack twice: its stages would share one set of "
                "parameters and one table file"},
        Mistake{"ServoWithVelocityLoop",
                including("joints:\n  settings:\n    elbow: {stack: [pi]}\n"), "",
                "joint elbow is a position servo"},
        Mistake{"PriorityOutOfRange", including("daemon:\n  rt_priority: 120\n"), "3:16",
                "daemon.rt_priority: expected an integer 0..99, found '120'"},
        Mistake{"TelemetryAboveTheTrajectoryRate", including("daemon:\n  telemetry_rate_hz: 60\n"),
                "3:22",
                "daemon.telemetry_rate_hz: 60 Hz is above the trajectory rate, 50 Hz (a trajectory "
                "tick every 0.02 s, 5 joint periods)"},
        Mistake{"ControlClientsOutOfRange", including("daemon:\n  control: {max_clients: 0}\n"),
                "3:26", "daemon.control.max_clients: expected an integer 1..1024, found '0'"},
        Mistake{"DuplicateKey", including("daemon: {rt_priority: 80, rt_priority: 0}\n"), "2:27",
                "daemon.rt_priority: duplicate key 'rt_priority' (first at line 2, column 10)"},
        Mistake{"NoSlotsLeftForReadOnlyPeers",
                including("daemon:\n  control: {max_clients: 2, operator_slots: 2}\n"), "3:45",
                "daemon.control.operator_slots: 2 slots kept for operators leave none of "
                "max_clients (2) for read-only peers"},
        Mistake{"UnknownOperatorGroup",
                including("daemon:\n  control: {operator_group: nosuchgroup}\n"), "3:29",
                "daemon.control.operator_group: 'nosuchgroup' is not a group of this system"},
        Mistake{"UnknownBackend", including("hal:\n  backend: warp\n"), "3:12",
                "unknown HAL backend 'warp'"},
        Mistake{"BadBoard",
                "hal:\n  backend: mock\n  period_s: 0.004\n  boards: 2\n  joints:\n"
                "    - {name: knee, board: 9, channel: 0, actuator: dc_motor, "
                "command_limit: 24, range: [-1, 1]}\n",
                "", "hal.joints[0].board"},
        Mistake{"GroupOfUnknownJoint", including("joints:\n  groups: {legs: [knee, ankle]}\n"),
                "3:25", "'ankle' is not a joint"},
        Mistake{"MissingInclude", "include: nowhere.yaml\n", "1:10: include",
                "cannot read the included file " +
                    (std::filesystem::temp_directory_path() / "jointd-cli-").string()},
        Mistake{"MissingIncludeErrno",
                "include: [" + (kConfigs / "mock_crouch.yaml").string() + ", nowhere.yaml]\n", "",
                "include[1]: cannot read the included file"},
        Mistake{"UnreadableUrdf", including("hal: {urdf: " + kConfigs.string() + "}\n"),
                "2:13: hal.urdf",
                "cannot read the robot's URDF " + kConfigs.string() + ": Is a directory (EISDIR)"},
        Mistake{"BalanceUrdfMoved", including("balance: {urdf: guroo.urdf}\n"),
                "2:17: balance.urdf", "has moved to `hal.urdf` (the robot's URDF is named once"},
        Mistake{"FoxgloveUrdfMoved", including("daemon: {foxglove: {urdf: guroo.urdf}}\n"),
                "2:27: daemon.foxglove.urdf", "has moved to `hal.urdf`"},
        Mistake{"SyntaxError", "motion: {kind: crouch\n", "", "YAML syntax error"}),
    [](const auto& info) { return std::string(info.param.name); });

// Seconds between the first two telemetry rows of a lockstep run of `config`.
double telemetry_row_interval(const std::string& config) {
  TempDir dir;
  const auto csv = dir.path() / "telemetry.csv";
  const Outcome out = run({"--config", dir.write("rate.yaml", config).string(), "--lockstep",
                           "--duration", "1", "--telemetry", csv.string()});
  EXPECT_EQ(out.exit_code, 0) << out.output;
  std::ifstream rows(csv);
  std::string header, first, second;
  std::getline(rows, header);
  std::getline(rows, first);
  std::getline(rows, second);
  return std::stod(second) - std::stod(first);  // time is the first column, in ms steps
}

TEST(Daemon, TelemetryRateIsCountedInTrajectoryTicksOfTheBackendsPeriod) {
  // GuRoo's 4 ms: a 50 Hz trajectory task, 25 rows a second is every second tick.
  EXPECT_NEAR(telemetry_row_interval(including("daemon: {telemetry_rate_hz: 25}\n")), 0.04, 1e-6);
  // A 2 ms loop has a 100 Hz trajectory task: 100 rows a second are allowed, 50 every second tick.
  const std::string fast = "hal: {period_s: 0.002}\n";
  EXPECT_NEAR(telemetry_row_interval(including(fast + "daemon: {telemetry_rate_hz: 100}\n")), 0.01,
              1e-6);
  EXPECT_NEAR(telemetry_row_interval(including(fast + "daemon: {telemetry_rate_hz: 50}\n")), 0.02,
              1e-6);
}

TEST(Daemon, DescribeConfigNeedsNoConfigAndAnyOtherRunDoes) {
  const Outcome described = run({"--describe-config"});
  EXPECT_EQ(described.exit_code, 0) << described.output;
  EXPECT_NE(described.output.find("| `telemetry_rate_hz` |"), std::string::npos);
  EXPECT_NE(described.output.find("| `supervisor.guard_trips` |"), std::string::npos);
  const Outcome without = run({"--lockstep"});
  EXPECT_EQ(without.exit_code, 2) << without.output;
  EXPECT_NE(without.output.find("--config is required"), std::string::npos) << without.output;
}

// The logger main() sets up is the one the daemon's code logs through: its level and format.
TEST(Daemon, LogLevelAndFormatApplyToTheWholeDaemon) {
  const std::string config = (kConfigs / "mock_crouch.yaml").string();
  const Outcome info = run({"--config", config, "--check"});
  EXPECT_EQ(info.exit_code, 0) << info.output;
  EXPECT_EQ(info.output.rfind("I ", 0), 0u) << info.output;  // "I hh:mm:ss.mmm message"
  EXPECT_NE(info.output.find("configuration valid"), std::string::npos) << info.output;
  const Outcome quiet = run({"--config", config, "--check", "--log-level", "warn"});
  EXPECT_EQ(quiet.exit_code, 0) << quiet.output;
  EXPECT_EQ(quiet.output.find("configuration valid"), std::string::npos) << quiet.output;
}

TEST(Daemon, PluginOfTheWrongAbiVersionIsRefusedByName) {
  TempDir dir;
  // The loader tests' plugin that declares another ABI version, installed under a plugin's name.
  std::filesystem::copy_file(std::filesystem::path(JOINTD_TEST_PLUGIN_DIR) / "wrong_abi.so",
                             dir.path() / "jointd_wrong_abi.so");
  const auto file = dir.write(
      "abi.yaml", including("joints:\n  settings:\n    knee: {stack: [wrong_abi, pi]}\n"));
  const Outcome out = run({"--config", file.string(), "--lockstep", "--duration", "1",
                           "--plugin-dir", dir.path().string()});
  EXPECT_EQ(out.exit_code, 2) << out.output;
  EXPECT_NE(out.output.find("jointd_wrong_abi.so"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("ABI version"), std::string::npos) << out.output;
}

TEST(Daemon, LockstepRunWritesAReportWithEveryCycle) {
  TempDir dir;
  const auto report = dir.path() / "report.json";
  const auto csv = dir.path() / "telemetry.csv";
  const Outcome out =
      run({"--config", (kConfigs / "mock_crouch.yaml").string(), "--lockstep", "--duration", "10.5",
           "--report", report.string(), "--telemetry", csv.string()});
  ASSERT_EQ(out.exit_code, 0) << out.output;
  const auto json = nlohmann::json::parse(std::ifstream(report));
  EXPECT_EQ(json["cycles"], 5);  // 0.5 s settle, then 2 s cycles until 10.5 s
  EXPECT_EQ(json["joints"].size(), 3u);
  EXPECT_EQ(json["joints"][0]["name"], "knee");
  EXPECT_EQ(json["joints"][0]["cycle_rms_deg"].size(), 5u);
  EXPECT_GT(json["joints"][0]["rms_deg"].get<double>(), 0.0);
  EXPECT_NEAR(json["simulated_s"].get<double>(), 10.5 + 0.2, 0.01);  // plus the stop ramp
  std::ifstream rows(csv);
  std::string header;
  std::getline(rows, header);
  EXPECT_EQ(header.rfind("time_s,phase,knee.desired_rad", 0), 0u);
  std::size_t lines = 0;
  for (std::string line; std::getline(rows, line);) ++lines;
  EXPECT_GE(lines, 50u * 10u);
}

TEST(Daemon, SigtermMidRunStillWritesACompleteReport) {
  TempDir dir;
  const auto report = dir.path() / "report.json";
  // Real time, no duration: only the signal ends it.
  Daemon daemon(
      {"--config", (kConfigs / "mock_crouch.yaml").string(), "--report", report.string()});
  std::this_thread::sleep_for(std::chrono::milliseconds(2800));
  daemon.signal(SIGTERM);
  const Outcome out = daemon.wait();
  ASSERT_EQ(out.exit_code, 0) << out.output;
  EXPECT_NE(out.output.find("stopping"), std::string::npos);
  const auto json = nlohmann::json::parse(std::ifstream(report));
  EXPECT_GE(json["cycles"].get<int>(), 1);
  EXPECT_GT(json["simulated_s"].get<double>(), 2.0);
  EXPECT_FALSE(json["lockstep"].get<bool>());
  // One wake-up latency per wait for the next tick: every tick but the last one waited. (How
  // many ticks ran depends on the machine's load; that they are all accounted for does not.)
  EXPECT_GT(json["ticks"].get<double>(), 1);
  EXPECT_EQ(json["latency_us"]["samples"].get<double>(), json["ticks"].get<double>() - 1);
}

TEST(Daemon, RealTimeRunOfFiveSecondsStopsByItself) {
  TempDir dir;
  const auto report = dir.path() / "report.json";
  const auto start = std::chrono::steady_clock::now();
  const Outcome out = run({"--config", (kConfigs / "mock_crouch.yaml").string(), "--duration", "5",
                           "--report", report.string()});
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  ASSERT_EQ(out.exit_code, 0) << out.output;
  const auto json = nlohmann::json::parse(std::ifstream(report));
  EXPECT_FALSE(json["lockstep"].get<bool>());
  // Loop time follows the wall clock: periods missed under load are skipped, not run late, so
  // the loop's time may end past the 5 s + 0.2 s ramp, never before it.
  EXPECT_GE(json["simulated_s"].get<double>(), 5.2 - 1e-9);
  EXPECT_NEAR(json["simulated_s"].get<double>(),
              0.004 * (json["ticks"].get<double>() + json["missed_periods"].get<double>()), 1e-6);
  EXPECT_GE(wall, 5.0);  // it really ran at the robot's pace, not as fast as it could
}

// A lockstep run of the mock crouch keeping its tables in the test's state folder, with
// `overrides`: its report and its output.
struct StatefulRun {
  nlohmann::json report;
  std::string output;
  double largest_motor_command = 0;  // V, of the knee and the hip over the whole run
};
StatefulRun stateful_run(const TempDir& dir, const std::string& overrides = "") {
  const auto report = dir.path() / "report.json";
  const auto csv = dir.path() / "telemetry.csv";
  const auto config = dir.write(
      "stateful.yaml",
      including("daemon: {state_dir: " + (dir.path() / "state").string() + "}\n" + overrides));
  const Outcome out = run({"--config", config.string(), "--lockstep", "--duration", "3", "--report",
                           report.string(), "--telemetry", csv.string()});
  EXPECT_EQ(out.exit_code, 0) << out.output;
  StatefulRun result{nlohmann::json::parse(std::ifstream(report)), out.output};
  // time, phase, then five columns a joint: desired, measured, error, correction, command.
  std::ifstream rows(csv);
  std::string line;
  std::getline(rows, line);
  while (std::getline(rows, line)) {
    std::vector<double> cells;
    std::stringstream cells_text(line);
    for (std::string cell; std::getline(cells_text, cell, ',');) cells.push_back(std::stod(cell));
    for (const std::size_t motor : {0u, 1u}) {
      result.largest_motor_command =
          std::max(result.largest_motor_command, std::abs(cells.at(2 + 5 * motor + 4)));
    }
  }
  return result;
}

TEST(Daemon, AStartAfterAnUncleanStopLeavesTheDrivesDisarmedAndTheMotionWaiting) {
  TempDir dir;
  const auto marker = dir.path() / "state" / "jointd.running";
  const StatefulRun clean = stateful_run(dir);
  EXPECT_EQ(clean.report["cycles"], 1) << "0.5 s settle, one 2 s cycle";
  EXPECT_FALSE(std::filesystem::exists(marker)) << "an orderly stop removes it";

  std::ofstream(marker) << "4242\n";  // what a crashed or killed run leaves
  const StatefulRun after_crash = stateful_run(dir);
  EXPECT_EQ(after_crash.report["cycles"], 0) << after_crash.output;
  EXPECT_GT(clean.largest_motor_command, 1.0);
  EXPECT_EQ(after_crash.largest_motor_command, 0.0) << "V: nothing was driven";
  EXPECT_NE(after_crash.output.find("the last run did not stop in order"), std::string::npos)
      << after_crash.output;
  EXPECT_NE(after_crash.output.find("`jointctl arm`, then `jointctl motion start`"),
            std::string::npos);
  EXPECT_FALSE(std::filesystem::exists(marker)) << "that run stopped in order";
  EXPECT_EQ(stateful_run(dir).report["cycles"], 1) << "and the next starts by itself again";
}

TEST(Daemon, MotionStartOnRequestLeavesTheDrivesDisarmedAndTheMotionWaiting) {
  TempDir dir;
  const StatefulRun waiting = stateful_run(dir, "motion: {start: on_request}\n");
  EXPECT_EQ(waiting.report["cycles"], 0) << waiting.output;
  EXPECT_EQ(waiting.largest_motor_command, 0.0);
  EXPECT_NE(waiting.output.find("motion.start on_request: the drives stay disarmed"),
            std::string::npos)
      << waiting.output;
  EXPECT_EQ(stateful_run(dir, "motion: {start: auto}\n").report["cycles"], 1);
}

TEST(Daemon, AnOrderlyStopDisarmsTheDrivesBeforeItSavesTheTables) {
  TempDir dir;
  const std::string output = stateful_run(dir).output;
  const std::size_t disarmed = output.find("drives disarmed");
  const std::size_t saved = output.find("saved 1 of 1 learned tables");
  ASSERT_NE(disarmed, std::string::npos) << output;
  ASSERT_NE(saved, std::string::npos) << output;
  EXPECT_LT(disarmed, saved) << output;
}

// An output path that cannot be written ends the run when it starts, with the path and the
// reason: exit 1 before the drives arm, not an abort, nor a run whose report is lost at its end.
struct UnwritableOutput {
  const char* name;
  std::vector<std::string> args;  // after --config; "DIR" is the test's folder
  std::string config;             // added to the mock config
};

void PrintTo(const UnwritableOutput& u, std::ostream* os) {
  *os << u.name;
}

class UnwritableOutputs : public ::testing::TestWithParam<UnwritableOutput> {};

TEST_P(UnwritableOutputs, EndTheRunBeforeAnythingMovesWithThePathAndTheReason) {
  const UnwritableOutput& u = GetParam();
  TempDir dir;
  dir.write("plain", "a file, not a folder\n");
  const std::string under_a_file = (dir.path() / "plain" / "out").string();
  const auto replace = [&](std::string text) {
    for (std::size_t at; (at = text.find("UNDER_A_FILE")) != std::string::npos;) {
      text.replace(at, 12, under_a_file);
    }
    return text;
  };
  const auto config = dir.write("run.yaml", including(replace(u.config)));
  std::vector<std::string> args{"--config", config.string(), "--lockstep", "--duration", "3"};
  for (const std::string& arg : u.args) args.push_back(replace(arg));
  const Outcome out = run(args);
  EXPECT_EQ(out.exit_code, 1) << out.output;
  EXPECT_NE(out.output.find(under_a_file + ": Not a directory (ENOTDIR); nothing moved"),
            std::string::npos)
      << out.output;
  EXPECT_EQ(out.output.find("uncaught"), std::string::npos) << out.output;
  EXPECT_EQ(out.output.find("fatal signal"), std::string::npos) << out.output;
  EXPECT_EQ(out.output.find("drives disarmed"), std::string::npos) << "never armed: " << out.output;
}

INSTANTIATE_TEST_SUITE_P(
    Daemon, UnwritableOutputs,
    ::testing::Values(UnwritableOutput{"Report", {"--report", "UNDER_A_FILE"}, ""},
                      UnwritableOutput{"Telemetry", {"--telemetry", "UNDER_A_FILE"}, ""},
                      UnwritableOutput{"Record", {"--record", "UNDER_A_FILE"}, ""},
                      UnwritableOutput{
                          "StateDirectory", {}, "daemon: {state_dir: UNDER_A_FILE}\n"}),
    [](const auto& info) { return std::string(info.param.name); });

}  // namespace
