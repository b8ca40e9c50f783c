// The control socket's methods on the real control loop (mock backend, FAM and PI plugins),
// in-process and ticked by the test: a read-only peer changes nothing; every change is logged with
// the peer and the old and new values; stats, the drives (the motion starts only with them armed),
// the motion library, the joints and the methods the dispatcher serves. The parameters' tests are
// control_service_params_test.cpp, the tables' control_service_tables_test.cpp.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <algorithm>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "control_service_fixture.hpp"

namespace jointd::test {
namespace {

// What a read-only peer may call: everything else is for operators.
const std::vector<std::string> kReadOnlyMethods{"methods",    "joints.list", "params.list",
                                                "params.get", "motion.list", "stats",
                                                "subscribe",  "unsubscribe"};

TEST_F(ControlService, AReadOnlyPeerReadsButEveryOtherMethodIsRefusedAndChangesNothing) {
  daemon_.tick(kSettleTicks);
  const Json methods = result_of(daemon_.call("methods"))["methods"];
  daemon_.set_access(control::Access::kReadOnly);
  EXPECT_TRUE(daemon_.call("stats").contains("result"));
  EXPECT_TRUE(daemon_.call("joints.list").contains("result"));
  EXPECT_TRUE(daemon_.call("params.list", {{"joints", "knee"}}).contains("result"));
  EXPECT_EQ(value("knee", "fam.alpha"), 0.05);
  EXPECT_TRUE(daemon_.call("subscribe", {{"stream", "cycles"}}).contains("result"));
  // Every method the dispatcher serves, those other parts of jointd add included.
  std::size_t refused = 0;
  for (const Json& m : methods) {
    const std::string name = m["method"];
    const bool reads =
        std::find(kReadOnlyMethods.begin(), kReadOnlyMethods.end(), name) != kReadOnlyMethods.end();
    EXPECT_EQ(m["access"], reads ? "read-only" : "operator") << name;
    if (reads) continue;
    const Json answer = daemon_.call(
        name, {{"joints", "knee"}, {"param", "fam.alpha"}, {"value", 1}, {"mode", "off"}});
    EXPECT_EQ(error_code(answer), -32001) << name << ": " << answer;
    EXPECT_NE(error_text(answer).find(name + " is for operators (root and jointd's own user); "
                                             "uid "),
              std::string::npos)
        << answer;
    ++refused;
  }
  EXPECT_GE(refused, 8u);  // params.set, learning.set, tables.*, motion.*, daemon.stop
  EXPECT_EQ(value("knee", "fam.alpha"), 0.05);
  EXPECT_EQ(result_of(daemon_.call("stats"))["joints"][0]["learning"], "on");
  EXPECT_FALSE(daemon_.loop().finished());
  daemon_.tick(1);
  EXPECT_TRUE(daemon_.loop().motion_running());
}

TEST_F(ControlService, EveryAcceptedChangeIsLoggedWithThePeerTheJointAndOldAndNew) {
  std::ostringstream text;
  const auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>(
      "test", std::make_shared<spdlog::sinks::ostream_sink_mt>(text)));
  daemon_.tick(kSettleTicks);
  const Json set =
      daemon_.call("params.set", {{"joints", "knee"}, {"param", "fam.alpha"}, {"value", 0.1}});
  const std::uint64_t tick = result_of(set)["changes"][0]["tick"];
  daemon_.call("learning.set", {{"joints", "knee"}, {"mode", "frozen"}});
  daemon_.call("tables.reset", {{"joints", "knee"}});
  daemon_.call("motion.stop");
  daemon_.call("stats");
  daemon_.call("daemon.stop");
  spdlog::set_default_logger(previous);
  const std::string log = text.str();
  const std::string peer = fmt::format("control: uid {} pid {} ", ::geteuid(), ::getpid());
  for (const std::string& line :
       {fmt::format("params.set: knee fam.alpha 0.05 -> 0.1 from tick {}", tick),
        std::string("learning.set: knee learning on -> frozen"),
        std::string("tables.reset: reset knee fam (tick "),
        std::string("motion.stop: motion stop requested (it was running)"),
        std::string("daemon.stop: controlled stop requested")}) {
    EXPECT_NE(log.find("[info] " + peer + line), std::string::npos) << line << "\n" << log;
  }
  EXPECT_EQ(log.find("stats"), std::string::npos) << log;  // reads are not changes
}
TEST_F(ControlService, StatsReportTheLoopTheJointsAndTheBoards) {
  daemon_.tick(kSettleTicks + kTicksPerCycle + 10);
  const Json stats = result_of(daemon_.call("stats"));
  EXPECT_EQ(stats["ticks"].get<std::uint64_t>(), kSettleTicks + kTicksPerCycle + 10);
  EXPECT_TRUE(stats["running"].get<bool>());
  EXPECT_TRUE(stats["motion_running"].get<bool>());
  ASSERT_EQ(stats["joints"].size(), 3u);
  EXPECT_EQ(stats["joints"][0]["name"], "knee");
  EXPECT_GT(stats["joints"][0]["last_cycle_rms_deg"].get<double>(), 0.0);
  EXPECT_EQ(stats["joints"][0]["learning"], "on");
  EXPECT_FALSE(stats["joints"][1].contains("learning"));
  ASSERT_EQ(stats["boards"].size(), 2u);
  EXPECT_TRUE(stats["boards"][0]["online"].get<bool>());
  EXPECT_EQ(stats["drives"], "armed");
  EXPECT_FALSE(stats["motion_waiting"].get<bool>());
  for (const char* key :
       {"overruns", "missed_periods", "telemetry_dropped", "cycles_dropped", "non_finite_faults"}) {
    EXPECT_TRUE(stats.contains(key)) << key;
  }
  EXPECT_TRUE(stats["latency_us"].contains("p99"));
  EXPECT_TRUE(stats["supervisor"].contains("rollbacks"));
}

TEST_F(ControlService, DrivesArmAndDisarmAndTheMotionStartsOnlyWithThemArmed) {
  daemon_.tick(kSettleTicks + kTicksPerCycle / 2);
  const Json disarmed = result_of(daemon_.call("drives.disarm"));
  EXPECT_EQ(disarmed["drives"], "disarmed");
  EXPECT_EQ(disarmed["requested"], "disarm");
  daemon_.tick(5);  // the next trajectory tick makes the motion wait
  EXPECT_TRUE(daemon_.loop().motion_waiting());
  const Json refused = daemon_.call("motion.start");
  EXPECT_EQ(error_code(refused), control::kRefused);
  EXPECT_EQ(error_text(refused),
            "the drives are disarmed: arm them first (drives.arm, jointctl arm)");
  const Json armed = result_of(daemon_.call("drives.arm"));
  EXPECT_EQ(armed["drives"], "armed");
  EXPECT_TRUE(armed["motion_waiting"].get<bool>());
  const Json started = result_of(daemon_.call("motion.start"));
  EXPECT_EQ(started["requested"], "start");
  daemon_.tick(kSettleTicks + 10);
  EXPECT_TRUE(daemon_.loop().motion_running());
  EXPECT_EQ(error_code(daemon_.call("drives.arm", {{"now", true}})), control::kInvalidParams);
}

TEST_F(ControlService, MotionListNamesTheLibraryAndAStartOfAnUnknownMotionIsRefused) {
  daemon_.tick(kSettleTicks + 5);
  const Json list = result_of(daemon_.call("motion.list"));
  EXPECT_EQ(list["motions"], Json::array({"crouch"}));
  EXPECT_EQ(list["default"], "crouch");
  EXPECT_EQ(list["current"], "crouch");
  EXPECT_TRUE(list["motion_running"].get<bool>());
  const Json unknown = daemon_.call("motion.start", {{"name", "jump"}});
  EXPECT_EQ(error_code(unknown), control::kInvalidParams);
  EXPECT_EQ(error_text(unknown), "no motion 'jump' in the library (motions: crouch)");
  EXPECT_EQ(result_of(daemon_.call("motion.start", {{"name", "crouch"}}))["motion"], "crouch");
}

// A motion.stop while a start of another motion is pending cancels it: one not yet taken by the
// loop, and one the loop took and that waits for the end of the current cycle. The answer and the
// audit line name the start cancelled; the motion that ran stays.
TEST(ControlServiceMotions, AStopCancelsAPendingSwitchAndItsAnswerAndAuditLineSaySo) {
  TempDir dir;
  LocalDaemon daemon(
      std::filesystem::path(JOINTD_SOURCE_DIR) / "tests/control/configs/control_two_motions.yaml",
      JOINTD_PLUGIN_BUILD_DIR, dir.path());
  std::ostringstream text;
  const auto previous = spdlog::default_logger();
  spdlog::set_default_logger(std::make_shared<spdlog::logger>(
      "test", std::make_shared<spdlog::sinks::ostream_sink_mt>(text)));
  daemon.tick(kSettleTicks + 10);
  ASSERT_EQ(result_of(daemon.call("motion.list"))["motions"].size(), 2u);
  for (const std::size_t ticks_between : {std::size_t{0}, std::size_t{10}}) {
    EXPECT_EQ(result_of(daemon.call("motion.start", {{"name", "again"}}))["motion"], "again");
    daemon.tick(ticks_between);  // 10: taken by the loop, waiting for the end of the cycle
    const Json stopped = result_of(daemon.call("motion.stop"));
    EXPECT_EQ(stopped.value("cancelled", ""), "again") << ticks_between << ": " << stopped;
    daemon.tick(1);
    EXPECT_EQ(result_of(daemon.call("motion.start"))["motion"], "crouch");  // runs on
    daemon.tick(10);
  }
  daemon.tick(kTicksPerCycle);
  EXPECT_EQ(result_of(daemon.call("motion.list"))["current"], "crouch");
  spdlog::set_default_logger(previous);
  const std::string log = text.str();
  std::size_t cancelled = 0;
  for (std::size_t at = 0; (at = log.find("motion.stop: motion stop requested (it was running); "
                                          "the pending start of again cancelled",
                                          at)) != std::string::npos;
       ++at) {
    ++cancelled;
  }
  EXPECT_EQ(cancelled, 2u) << log;
}

TEST_F(ControlService, JointsListShowsStacksHardwareAndGroups) {
  const Json list = result_of(daemon_.call("joints.list"));
  ASSERT_EQ(list["joints"].size(), 3u);
  EXPECT_EQ(list["joints"][0]["stack"], Json::array({"fam", "pi"}));
  EXPECT_EQ(list["joints"][2]["actuator"], "servo");
  EXPECT_EQ(list["joints"][2]["stack"], Json::array());
  EXPECT_EQ(list["groups"]["legs"], Json::array({"knee", "hip"}));
  const Json params = result_of(daemon_.call("params.list", {{"joints", "hip"}}));
  ASSERT_EQ(params["params"].size(), 5u);  // the PI's
  EXPECT_EQ(params["params"][2]["param"], "output_limit");
  EXPECT_EQ(params["params"][2]["configured"], 12);
  EXPECT_EQ(params["params"][2]["limit"], true);
  EXPECT_EQ(params["params"][3]["choices"],
            Json::array({"back_calculation", "conditional", "none"}));
}

TEST_F(ControlService, MethodsListsWhatTheDispatcherServes) {
  const Json methods = result_of(daemon_.call("methods"))["methods"];
  std::vector<std::string> names;
  for (const Json& m : methods) names.push_back(m["method"]);
  for (const char* expected :
       {"joints.list", "params.list", "params.get", "params.set", "learning.set", "tables.save",
        "tables.load", "tables.reset", "stats", "subscribe", "unsubscribe", "motion.start",
        "motion.stop", "drives.arm", "drives.disarm", "daemon.stop"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), expected), names.end()) << expected;
  }
  EXPECT_TRUE(result_of(daemon_.call("subscribe", {{"stream", "cycles"}})).contains("subscribed"));
  EXPECT_TRUE(daemon_.subscribed());
}

}  // namespace
}  // namespace jointd::test
