#include <gtest/gtest.h>
#include <jointd/settings/config_reader.hpp>

#include <string>

namespace jointd::settings {
namespace {

// Runs `read` on `hal` parsed from `text` (as file "cfg.yaml") and returns the error it throws.
template <class Read>
std::string error_of(const std::string& text, Read read) {
  const YAML::Node root = YAML::Load(text);
  const ConfigSource source{root["hal"], "dir/cfg.yaml"};
  try {
    read(ConfigReader(source));
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "no error";
}

TEST(ConfigReader, WrongTypeNamesFileLineColumnKeyAndValue) {
  const std::string text = "hal:\n  joints:\n    - {board: 0}\n    - {board: x}\n";
  EXPECT_EQ(
      error_of(text, [](const ConfigReader& hal) { hal["joints"][1]["board"].integer(0, 5); }),
      "dir/cfg.yaml:4:15: hal.joints[1].board: expected an integer 0..5, found 'x'");
}

TEST(ConfigReader, AMissingSectionIsAMessageNotAYamlCppError) {
  // yaml-cpp throws InvalidNode when a missing node is asked whether it is a map or a list.
  EXPECT_EQ(error_of("hal:\n  period_s: 0.004\n",
                     [](const ConfigReader& hal) { hal["socketcan"].allow_only({"interface"}); }),
            "dir/cfg.yaml:2:3: hal.socketcan: expected a map, found nothing");
  EXPECT_EQ(error_of("hal:\n  period_s: 0.004\n",
                     [](const ConfigReader& hal) { hal["joints"].text_list(); }),
            "dir/cfg.yaml:2:3: hal.joints: expected a list, found nothing");
  EXPECT_EQ(error_of("hal:\n  period_s: 0.004\n",
                     [](const ConfigReader& hal) {
                       if (hal["joints"].is_sequence() || hal["joints"].size() != 0)
                         hal.fail("seen");
                     }),
            "no error");
}

TEST(ConfigReader, OutOfRangeNumber) {
  EXPECT_EQ(error_of("hal:\n  period_s: 7\n",
                     [](const ConfigReader& hal) { hal["period_s"].number(0.001, 1); }),
            "dir/cfg.yaml:2:13: hal.period_s: expected a number in [0.001, 1], found '7'");
}

TEST(ConfigReader, MissingKeyIsReportedAtItsParent) {
  EXPECT_EQ(
      error_of("hal:\n  sim:\n    seed: 1\n",
               [](const ConfigReader& hal) { hal["sim"]["motor"]["gear_ratio"].number(1, 2); }),
      "dir/cfg.yaml:3:5: hal.sim.motor.gear_ratio: missing (expected a number in [1, 2])");
}

TEST(ConfigReader, UnknownKeyListsTheAllowedOnes) {
  EXPECT_EQ(
      error_of("hal:\n  period: 0.004\n",
               [](const ConfigReader& hal) {
                 hal.allow_only({"period_s", "boards"});
               }),
      "dir/cfg.yaml:2:11: hal.period: unknown key (did you mean 'period_s'?) (expected one of: "
      "period_s, boards)");
}

TEST(ConfigReader, ChoiceAndListShape) {
  EXPECT_EQ(error_of("hal:\n  kind: stepper\n",
                     [](const ConfigReader& hal) {
                       hal["kind"].choice({"dc_motor", "servo"});
                     }),
            "dir/cfg.yaml:2:9: hal.kind: expected one of dc_motor, servo, found 'stepper'");
  EXPECT_EQ(error_of("hal:\n  range: [1, 2, 3]\n",
                     [](const ConfigReader& hal) { hal["range"].numbers(2, -5, 5); }),
            "dir/cfg.yaml:2:10: hal.range: expected a list of 2 numbers, found a list");
}

TEST(ConfigReader, ReadsValuesAndFallbacks) {
  const YAML::Node root =
      YAML::Load("hal:\n  a: 2.5\n  b: 7\n  c: yes\n  d: servo\n  e: [1, -2]\n");
  const ConfigSource source{root["hal"], "cfg.yaml"};
  const ConfigReader hal(source);
  EXPECT_EQ(hal["a"].number(0, 10), 2.5);
  EXPECT_EQ(hal["b"].integer(0, 10), 7);
  EXPECT_TRUE(hal["c"].boolean_or(false));
  EXPECT_EQ(hal["d"].choice({"dc_motor", "servo"}), 1u);
  EXPECT_EQ(hal["e"].numbers(2, -5, 5), (std::vector<double>{1, -2}));
  EXPECT_EQ(hal["missing"].number_or(4.0, 0, 10), 4.0);
  EXPECT_EQ(hal["missing"].choice_or(0, {"x"}), 0u);
  EXPECT_EQ(hal.keys(), (std::vector<std::string>{"a", "b", "c", "d", "e"}));
}

TEST(ConfigReader, PathsResolveAgainstTheFileThatSetThem) {
  const YAML::Node root = YAML::Load("hal:\n  model: ../robot.urdf\n  absolute: /opt/r.urdf\n");
  const ConfigSource source{root["hal"], "/etc/jointd/hal/base.yaml"};
  const ConfigReader hal(source);
  EXPECT_EQ(hal["model"].path_value(), std::filesystem::path("/etc/jointd/hal/../robot.urdf"));
  EXPECT_EQ(hal["absolute"].path_value(), std::filesystem::path("/opt/r.urdf"));
}

TEST(ConfigReader, LocationsComeFromTheSourceWhenItMergesFiles) {
  const YAML::Node root = YAML::Load("hal:\n  model: robot.urdf\n  seed: x\n");
  const ConfigSource source{
      root["hal"], "main.yaml", [](std::string_view key) {
        return std::string(key == "hal.seed" ? "override.yaml:9:3" : "/cfg/sim.yaml:4:10");
      }};
  const ConfigReader hal(source);
  EXPECT_EQ(hal["model"].path_value(), std::filesystem::path("/cfg/robot.urdf"));
  try {
    hal["seed"].integer(0, 9);
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_STREQ(e.what(), "override.yaml:9:3: hal.seed: expected an integer 0..9, found 'x'");
  }
}

}  // namespace
}  // namespace jointd::settings
