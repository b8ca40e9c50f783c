// The control socket's parameter methods on the real control loop, ticked by the test so every
// acknowledgement tick is exact: a change is validated completely before anything is published
// and takes effect at the tick it reports; limits only tighten; values are numbers, bools or
// their names; a bad request gets an error naming the mistake and changes nothing.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <ostream>
#include <string>

#include "control_service_fixture.hpp"

namespace jointd::test {
namespace {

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

}  // namespace
}  // namespace jointd::test
