// The control socket's methods against the real control loop (mock backend, FAM and PI plugins),
// in-process and ticked by the test, so every acknowledgement tick is exact: parameters are
// validated completely before anything is published and take effect at the tick they report;
// limits only tighten; learning switches; tables round-trip through their files; the drives arm
// and disarm, and the motion starts only with them armed; a read-only peer changes nothing; every
// change is logged with the peer and the old and new values.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <spdlog/sinks/ostream_sink.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <jointd/learned_state.hpp>
#include <jointd/persist/atomic_file.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "control_mock.hpp"
#include "local_daemon.hpp"

namespace jointd::test {
namespace {

using control::Json;

constexpr std::size_t kSettleTicks = 125;

class TempDir {
 public:
  TempDir() {
    path_ = std::filesystem::temp_directory_path() /
            ("jointd-control-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

const Json& result_of(const Json& response) {
  EXPECT_TRUE(response.contains("result")) << response;
  return response.contains("result") ? response["result"] : response;
}

int error_code(const Json& response) {
  EXPECT_TRUE(response.contains("error")) << response;
  return response.contains("error") ? response["error"]["code"].get<int>() : 0;
}

std::string error_text(const Json& response) {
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

TEST_F(ControlService, ASetIsAnsweredWithTheTickFromWhichItTookEffect) {
  daemon_.tick(kSettleTicks + 37);
  const std::uint64_t before = daemon_.loop().counters().ticks;
  const Json set =
      daemon_.call("params.set", {{"joints", "knee"}, {"param", "fam.alpha"}, {"value", 0.1}});
  const Json& change = result_of(set)["changes"][0];
  EXPECT_EQ(change["joint"], "knee");
  EXPECT_EQ(change["controller"], "fam");
  EXPECT_EQ(change["previous"], 0.05);
  EXPECT_EQ(change["value"], 0.1);
  const std::uint64_t tick = change["tick"].get<std::uint64_t>();
  // The FAM runs at the 50 Hz trajectory ticks: the first one after the publish took it.
  EXPECT_GE(tick, before);
  EXPECT_LT(tick, before + 5);
  EXPECT_EQ(tick % 5, 0u);
  EXPECT_DOUBLE_EQ(change["time_s"].get<double>(), static_cast<double>(tick) * 0.004);
  EXPECT_EQ(fam().params_acknowledged().tick, tick);
  EXPECT_EQ(value("knee", "alpha"), 0.1);

  // The 250 Hz PI takes a change at the very next tick.
  const std::uint64_t now = daemon_.loop().counters().ticks;
  const Json kp =
      daemon_.call("params.set", {{"joints", "hip"}, {"param", "pi.kp"}, {"value", 15}});
  EXPECT_EQ(result_of(kp)["changes"][0]["tick"].get<std::uint64_t>(), now);
}

TEST_F(ControlService, AGroupOrAllSetsEveryMemberThatHasTheController) {
  const Json legs =
      daemon_.call("params.set", {{"joints", "legs"}, {"param", "kp"}, {"value", 15}});
  ASSERT_EQ(result_of(legs)["changes"].size(), 2u);
  EXPECT_EQ(pi(0).params()[0], 15);
  EXPECT_EQ(pi(1).params()[0], 15);
  const Json all =
      daemon_.call("params.set", {{"joints", "all"}, {"param", "fam.alpha"}, {"value", 0.2}});
  ASSERT_EQ(result_of(all)["changes"].size(), 1u);  // the knee alone has a FAM
  const Json listed =
      daemon_.call("params.get", {{"joints", Json::array({"hip", "knee"})}, {"param", "pi.ki"}});
  EXPECT_EQ(result_of(listed)["params"].size(), 2u);
  EXPECT_EQ(result_of(listed)["params"][0]["joint"], "hip");
}

TEST_F(ControlService, AValueOutsideItsDeclaredRangeIsRefusedAndNothingChanges) {
  const Json out =
      daemon_.call("params.set", {{"joints", "knee"}, {"param", "fam.alpha"}, {"value", 50}});
  EXPECT_EQ(error_code(out), control::kInvalidParams);
  EXPECT_NE(error_text(out).find("joint knee: fam.alpha: 50 is outside [0, 10]"), std::string::npos)
      << out;
  EXPECT_EQ(value("knee", "fam.alpha"), 0.05);
  EXPECT_EQ(fam().params_acknowledged().generation, 0u);  // nothing was published

  // -1 is the queue's `auto` (JOINTD_PARAM_AUTO_VALUE), so the number below the range is -2.
  for (const Json& bad : {Json(-2), Json(1.5), Json("fast")}) {
    const Json r = daemon_.call(
        "params.set", {{"joints", "knee"}, {"param", "fam.actuator_delay_ticks"}, {"value", bad}});
    EXPECT_EQ(error_code(r), control::kInvalidParams) << bad;
  }
}

TEST_F(ControlService, ParametersFixedAtConfigureCannotChangeWhileRunning) {
  const Json r =
      daemon_.call("params.set", {{"joints", "knee"}, {"param", "fam.phase_sets"}, {"value", 18}});
  EXPECT_EQ(error_code(r), control::kNotPermitted);
  EXPECT_NE(error_text(r).find("cannot change while the controller runs"), std::string::npos);
}

TEST_F(ControlService, LimitsTightenAtRuntimeButNeverLoosenPastTheConfig) {
  const auto set = [&](const char* joints, const char* param, double v) {
    return daemon_.call("params.set", {{"joints", joints}, {"param", param}, {"value", v}});
  };
  EXPECT_TRUE(set("knee", "fam.max_correction", 0.1).contains("result"));
  EXPECT_TRUE(set("knee", "fam.max_correction", 0.2).contains("result"));  // back to the config's
  const Json loosen = set("knee", "fam.max_correction", 0.3);
  EXPECT_EQ(error_code(loosen), control::kNotPermitted);
  EXPECT_NE(error_text(loosen).find("would loosen the configured limit 0.2 rad"), std::string::npos)
      << loosen;
  EXPECT_EQ(value("knee", "fam.max_correction"), 0.2);

  // All or nothing: 20 V tightens the knee's 24 V but would loosen the hip's configured 12 V.
  const Json both = set("legs", "pi.output_limit", 20);
  EXPECT_EQ(error_code(both), control::kNotPermitted);
  EXPECT_NE(error_text(both).find("joint hip"), std::string::npos) << both;
  EXPECT_EQ(pi(0).params()[2], 24);
  EXPECT_EQ(pi(1).params()[2], 12);
  EXPECT_TRUE(set("legs", "pi.output_limit", 10).contains("result"));
  EXPECT_EQ(pi(0).params()[2], 10);
  EXPECT_EQ(pi(1).params()[2], 10);
}

TEST_F(ControlService, ValuesAreTakenAsNumbersBoolsOrTheirNames) {
  EXPECT_TRUE(daemon_
                  .call("params.set",
                        {{"joints", "knee"}, {"param", "fam.update_rule"}, {"value", "max_only"}})
                  .contains("result"));
  EXPECT_EQ(value("knee", "fam.update_rule"), 2);
  EXPECT_TRUE(
      daemon_.call("params.set", {{"joints", "knee"}, {"param", "fam.update_rule"}, {"value", 0}})
          .contains("result"));
  EXPECT_TRUE(
      daemon_.call("params.set", {{"joints", "knee"}, {"param", "fam.learning"}, {"value", false}})
          .contains("result"));
  EXPECT_EQ(value("knee", "fam.learning"), 0);
  EXPECT_TRUE(
      daemon_.call("params.set", {{"joints", "knee"}, {"param", "fam.alpha"}, {"value", "0.07"}})
          .contains("result"));
  EXPECT_EQ(value("knee", "fam.alpha"), 0.07);
  const Json text = daemon_.call("params.get", {{"joints", "knee"}, {"param", "fam.update_rule"}});
  EXPECT_EQ(result_of(text)["params"][0]["text"], "every_active");
}

TEST_F(ControlService, JsonTrueIsNoNumberForANumericParameter) {
  for (const Json& value : {Json(true), Json(false)}) {
    const Json set =
        daemon_.call("params.set", {{"joints", "knee"}, {"param", "fam.alpha"}, {"value", value}});
    EXPECT_EQ(error_code(set), -32602) << set;
    EXPECT_NE(error_text(set).find("joint knee: fam.alpha: " + value.dump() +
                                   " is a bool; this parameter is double (give a number)"),
              std::string::npos)
        << set;
  }
  const Json kp =
      daemon_.call("params.set", {{"joints", "hip"}, {"param", "pi.kp"}, {"value", true}});
  EXPECT_EQ(error_code(kp), -32602) << kp;
  EXPECT_EQ(value("knee", "fam.alpha"), 0.05);
  EXPECT_EQ(value("hip", "pi.kp"), 20);
  // A bool parameter takes a bool.
  EXPECT_TRUE(
      daemon_.call("params.set", {{"joints", "knee"}, {"param", "fam.learning"}, {"value", false}})
          .contains("result"));
}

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

struct BadRequest {
  const char* name;
  const char* method;
  Json params;
  int code;
  const char* words;
};

void PrintTo(const BadRequest& b, std::ostream* os) {
  *os << b.name;
}

class ControlServiceRefuses : public ControlService,
                              public ::testing::WithParamInterface<BadRequest> {};

TEST_P(ControlServiceRefuses, WithAnErrorNamingTheMistake) {
  const BadRequest& b = GetParam();
  const Json r = daemon_.call(b.method, b.params);
  EXPECT_EQ(error_code(r), b.code) << r;
  EXPECT_NE(error_text(r).find(b.words), std::string::npos) << r;
  // The daemon runs on, its parameters as configured.
  daemon_.tick(10);
  EXPECT_EQ(fam().params_acknowledged().generation, 0u);
}

INSTANTIATE_TEST_SUITE_P(
    ControlService, ControlServiceRefuses,
    ::testing::Values(
        BadRequest{"UnknownJoint",
                   "params.get",
                   {{"joints", "kneee"}, {"param", "kp"}},
                   control::kInvalidParams,
                   "no joint or group \"kneee\" (did you mean 'knee'?) (joints: knee, hip, elbow; "
                   "groups: legs)"},
        BadRequest{
            "UnknownParam",
            "params.get",
            {{"joints", "knee"}, {"param", "fam.alpah"}},
            control::kInvalidParams,
            "joint knee has no parameter \"fam.alpah\" (did you mean 'fam.alpha'?) (its stack: "
            "fam, pi)"},
        BadRequest{"ParamOfNoSelectedJoint",
                   "params.get",
                   {{"joints", "legs"}, {"param", "nope"}},
                   control::kInvalidParams,
                   "none of the joints selected by \"legs\""},
        BadRequest{"JointsNotAName",
                   "params.get",
                   {{"joints", 5}, {"param", "kp"}},
                   control::kInvalidParams,
                   "\"joints\" must be"},
        BadRequest{"JointsEmptyList",
                   "params.get",
                   {{"joints", Json::array()}, {"param", "kp"}},
                   control::kInvalidParams,
                   "\"joints\" must be"},
        BadRequest{"ParamNotAString",
                   "params.get",
                   {{"joints", "knee"}, {"param", 3}},
                   control::kInvalidParams,
                   "\"param\" must be a string"},
        BadRequest{"ValueAnObject",
                   "params.set",
                   {{"joints", "knee"}, {"param", "fam.alpha"}, {"value", Json::object()}},
                   control::kInvalidParams,
                   "\"value\" must be a number, a bool or a string"},
        BadRequest{"ValueMissing",
                   "params.set",
                   {{"joints", "knee"}, {"param", "fam.alpha"}},
                   control::kInvalidParams,
                   "missing parameter \"value\""},
        BadRequest{"MisspelledField",
                   "params.set",
                   {{"jionts", "knee"}, {"param", "fam.alpha"}, {"value", 1}},
                   control::kInvalidParams,
                   "unknown parameter \"jionts\""},
        BadRequest{"UnknownLearningMode",
                   "learning.set",
                   {{"joints", "knee"}, {"mode", "maybe"}},
                   control::kInvalidParams,
                   "on, frozen or off"},
        BadRequest{"LearningOnAJointWithoutLearner",
                   "learning.set",
                   {{"joints", "hip"}, {"mode", "off"}},
                   control::kInvalidParams,
                   "no learning controller on the joints selected by \"hip\""},
        BadRequest{"TablesOfAnotherController",
                   "tables.reset",
                   {{"joints", "knee"}, {"controller", "ilc"}},
                   control::kInvalidParams,
                   "no learning controller named ilc"},
        BadRequest{"UnknownStream",
                   "subscribe",
                   {{"stream", "telemetry"}},
                   control::kInvalidParams,
                   "no stream \"telemetry\""},
        BadRequest{"ParamsForAMethodWithout",
                   "stats",
                   {{"verbose", true}},
                   control::kInvalidParams,
                   "this method takes none"}),
    [](const auto& info) { return std::string(info.param.name); });

TEST_F(ControlService, LearningOffTakesTheCorrectionOutAndFrozenKeepsTheTable) {
  daemon_.tick(kSettleTicks + 2 * kTicksPerCycle);
  knee_corrections();
  daemon_.tick(50);
  const std::vector<double> learned = knee_corrections();
  ASSERT_TRUE(std::any_of(learned.begin(), learned.end(), [](double c) { return c != 0; }));

  const Json off = daemon_.call("learning.set", {{"joints", "knee"}, {"mode", "off"}});
  EXPECT_EQ(result_of(off)["joints"][0]["mode"], "off");
  knee_corrections();
  daemon_.tick(100);
  for (double c : knee_corrections()) EXPECT_EQ(c, 0.0);
  EXPECT_EQ(result_of(daemon_.call("joints.list"))["joints"][0]["learning"], "off");

  EXPECT_TRUE(
      daemon_.call("learning.set", {{"joints", "legs"}, {"mode", "frozen"}}).contains("result"));
  const std::vector<double> table = cells_of(knee_table());
  daemon_.tick(kTicksPerCycle);
  EXPECT_EQ(cells_of(knee_table()), table);  // applied, not changed
  const std::vector<double> frozen = knee_corrections();
  EXPECT_TRUE(std::any_of(frozen.begin(), frozen.end(), [](double c) { return c != 0; }));

  EXPECT_TRUE(
      daemon_.call("learning.set", {{"joints", "knee"}, {"mode", "on"}}).contains("result"));
  daemon_.tick(kTicksPerCycle);
  EXPECT_NE(cells_of(knee_table()), table);
}

TEST_F(ControlService, TablesSaveResetAndLoadRoundTripThroughTheirFile) {
  daemon_.tick(kSettleTicks + 2 * kTicksPerCycle);
  // Frozen, so the table changes only by the operations under test.
  ASSERT_TRUE(
      daemon_.call("learning.set", {{"joints", "knee"}, {"mode", "frozen"}}).contains("result"));
  const Json saved = daemon_.call("tables.save");
  const Json& entry = result_of(saved)["tables"][0];
  EXPECT_EQ(entry["joint"], "knee");
  EXPECT_EQ(entry["controller"], "fam");
  const std::filesystem::path file = dir_.path() / "crouch/knee.fam.table";
  EXPECT_EQ(entry["file"], file.string());
  const std::vector<std::byte> on_disk = persist::read_file(file);
  EXPECT_EQ(entry["bytes"].get<std::size_t>(), on_disk.size());
  const std::vector<double> learned = cells_of(on_disk);
  ASSERT_TRUE(std::any_of(learned.begin(), learned.end(), [](double c) { return c != 0; }));

  EXPECT_TRUE(daemon_.call("tables.reset", {{"joints", "knee"}}).contains("result"));
  const std::vector<double> reset = cells_of(knee_table());
  EXPECT_TRUE(std::all_of(reset.begin(), reset.end(), [](double c) { return c == 0; }));

  EXPECT_TRUE(daemon_.call("tables.load", {{"controller", "fam"}}).contains("result"));
  EXPECT_EQ(knee_table(), on_disk);
}

TEST_F(ControlService, ATableOfAnotherShapeIsRefusedWithTheReason) {
  const learned::Shape other{{18, 64, 0, 0}, {1.0, 0.1, 0, 0}};
  std::vector<double> cells(other.cell_count(), 0.01);
  std::vector<std::byte> blob(learned::blob_size(other));
  ASSERT_TRUE(learned::write_blob(blob, "fam", "knee", other, cells, 7));
  ASSERT_TRUE(learned::seal(blob));
  persist::write_file_atomically(dir_.path() / "crouch/knee.fam.table", blob);
  const std::vector<std::byte> before = knee_table();

  const Json r = daemon_.call("tables.load");
  EXPECT_EQ(error_code(r), control::kRefused);
  EXPECT_NE(error_text(r).find("knee fam (crouch): table refused: axis 0 has 18 sets, expected 36"),
            std::string::npos)
      << r;
  EXPECT_EQ(knee_table(), before);
}

TEST_F(ControlService, LoadingWithoutATableFileIsAnIoError) {
  const Json r = daemon_.call("tables.load");
  EXPECT_EQ(error_code(r), control::kIoError);
  EXPECT_NE(error_text(r).find("knee fam: cannot load its table: open"), std::string::npos) << r;
}

TEST_F(ControlService, AfterTheLoopStoppedTablesStillSaveAndParametersAreRefused) {
  daemon_.tick(kSettleTicks + kTicksPerCycle);
  EXPECT_EQ(result_of(daemon_.call("daemon.stop"))["stopping"], true);
  daemon_.tick(1000);  // the 0.2 s ramp
  ASSERT_TRUE(daemon_.loop().finished());
  EXPECT_TRUE(daemon_.call("tables.save").contains("result"));
  EXPECT_TRUE(std::filesystem::exists(dir_.path() / "crouch/knee.fam.table"));
  const Json r =
      daemon_.call("params.set", {{"joints", "knee"}, {"param", "fam.alpha"}, {"value", 0.1}});
  EXPECT_EQ(error_code(r), control::kUnavailable);
  EXPECT_EQ(error_code(daemon_.call("motion.stop")), control::kUnavailable);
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

TEST(ControlServiceStacks, AParameterTwoControllersDeclareMustBeNamedWithItsController) {
  TempDir dir;
  const std::filesystem::path config = dir.path() / "two_learners.yaml";
  std::ofstream(config) << "include: " << kConfig.string()
                        << "\njoints:\n  settings:\n    knee: {stack: [fam, ilc, pi]}\n";
  LocalDaemon daemon(config, JOINTD_PLUGIN_BUILD_DIR, dir.path());
  const Json ambiguous = daemon.call("params.get", {{"joints", "knee"}, {"param", "learning"}});
  EXPECT_EQ(error_code(ambiguous), control::kInvalidParams);
  EXPECT_EQ(error_text(ambiguous),
            "joint knee: more than one controller declares \"learning\"; name it as "
            "CONTROLLER.learning (fam, ilc, pi)");
  const Json named = daemon.call("params.get", {{"joints", "knee"}, {"param", "ilc.learning"}});
  EXPECT_EQ(result_of(named)["params"][0]["controller"], "ilc");
}

TEST(ControlServiceWarmStart, ARestartLoadsTheMatchingTableAndSetsAsideOneThatDoesNot) {
  TempDir dir;
  std::vector<std::byte> learned;
  {
    LocalDaemon first(kConfig, JOINTD_PLUGIN_BUILD_DIR, dir.path());
    first.tick(kSettleTicks + 2 * kTicksPerCycle);
    ASSERT_TRUE(first.call("tables.save").contains("result"));
    learned = persist::read_file(dir.path() / "crouch/knee.fam.table");
  }
  {
    LocalDaemon second(kConfig, JOINTD_PLUGIN_BUILD_DIR, dir.path());
    ASSERT_TRUE(second.call("tables.save").contains("result"));  // what it started with
    EXPECT_EQ(persist::read_file(dir.path() / "crouch/knee.fam.table"), learned);
  }
  // The same joints with another FAM shape: the table does not match and is kept aside.
  const std::filesystem::path other = dir.path() / "other.yaml";
  std::ofstream(other) << "include: " << kConfig.string()
                       << "\njoints:\n  settings:\n    knee: {fam: {phase_sets: 18}}\n";
  LocalDaemon third(other, JOINTD_PLUGIN_BUILD_DIR, dir.path());
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "crouch/knee.fam.table"));
  EXPECT_EQ(persist::read_file(dir.path() / "crouch/knee.fam.table.rejected.1"), learned);
}

}  // namespace
}  // namespace jointd::test
