#include "params.hpp"

#include <gtest/gtest.h>

#include <array>
#include <limits>
#include <string>
#include <vector>

#include "plugin_loader.hpp"
#include "sample_descriptor.hpp"

namespace jointd::loader {
namespace {

class Params : public ::testing::Test {
 protected:
  const jointd_controller_descriptor& d() const { return sample_.descriptor; }
  test::SampleDescriptor sample_;
  std::vector<double> values_ = default_param_values(sample_.descriptor);
};

TEST_F(Params, DefaultsFollowDeclarationOrder) {
  EXPECT_EQ(values_, (std::vector<double>{10.0, 12.0, 0.0, 1.0}));
}

TEST_F(Params, FindsParametersByName) {
  EXPECT_EQ(find_param(d(), "gain"), 0u);
  EXPECT_EQ(find_param(d(), "mode"), 3u);
  EXPECT_EQ(find_param(d(), "gai"), std::nullopt);
}

TEST_F(Params, SetsANumberFromText) {
  EXPECT_EQ(set_param(d(), values_, "gain", "12.5"), "");
  EXPECT_EQ(values_[0], 12.5);
  EXPECT_EQ(set_param(d(), values_, "gain", " +1e1 "), "");
  EXPECT_EQ(values_[0], 10.0);
  EXPECT_EQ(set_param(d(), values_, "queue_ticks", "6"), "");
  EXPECT_EQ(values_[1], 6.0);
}

TEST_F(Params, RefusesAValueOutsideTheRangeWithItsUnit) {
  EXPECT_EQ(set_param(d(), values_, "gain", "120"),
            "sample.gain: 120 is outside [0, 100] V/(rad/s)");
  EXPECT_EQ(set_param(d(), values_, "gain", -0.5),
            "sample.gain: -0.5 is outside [0, 100] V/(rad/s)");
  EXPECT_EQ(set_param(d(), values_, "queue_ticks", "51"),
            "sample.queue_ticks: 51 is outside [0, 50] ticks");
  EXPECT_EQ(values_, default_param_values(d())) << "a refused value leaves the vector alone";
}

TEST_F(Params, RefusesTextThatIsNotANumber) {
  EXPECT_EQ(set_param(d(), values_, "gain", "12 V"), "sample.gain: \"12 V\" is not a number");
  EXPECT_EQ(set_param(d(), values_, "gain", ""), "sample.gain: \"\" is not a number");
  EXPECT_EQ(set_param(d(), values_, "gain", "+-3"), "sample.gain: \"+-3\" is not a number");
  EXPECT_EQ(set_param(d(), values_, "gain", "nan"), "sample.gain: nan is not a finite number");
  EXPECT_EQ(set_param(d(), values_, "gain", std::numeric_limits<double>::infinity()),
            "sample.gain: inf is not a finite number");
}

TEST_F(Params, IntsMustBeWhole) {
  EXPECT_EQ(set_param(d(), values_, "queue_ticks", "2.5"),
            "sample.queue_ticks: 2.5 is not a whole number");
  EXPECT_EQ(set_param(d(), values_, "queue_ticks", 3.0), "");
  EXPECT_EQ(values_[1], 3.0);
}

TEST_F(Params, BoolsTakeTrueFalseOneOrZero) {
  for (const char* yes : {"true", "True", "TRUE", "1"}) {
    values_[2] = 0.0;
    EXPECT_EQ(set_param(d(), values_, "frozen", yes), "") << yes;
    EXPECT_EQ(values_[2], 1.0) << yes;
  }
  for (const char* no : {"false", "False", "0"}) {
    values_[2] = 1.0;
    EXPECT_EQ(set_param(d(), values_, "frozen", no), "") << no;
    EXPECT_EQ(values_[2], 0.0) << no;
  }
  EXPECT_EQ(set_param(d(), values_, "frozen", "yes"),
            "sample.frozen: \"yes\" is not a bool; use true, false, 1 or 0");
  EXPECT_EQ(set_param(d(), values_, "frozen", 0.5), "sample.frozen: 0.5 is not a bool; use 0 or 1");
}

TEST_F(Params, EnumsTakeAChoiceNameOrIndex) {
  EXPECT_EQ(set_param(d(), values_, "mode", "slow"), "");
  EXPECT_EQ(values_[3], 0.0);
  EXPECT_EQ(set_param(d(), values_, "mode", "medium"),
            "sample.mode: \"medium\" is not one of slow, fast");
  EXPECT_EQ(set_param(d(), values_, "mode", 1.0), "");
  EXPECT_EQ(values_[3], 1.0);
  EXPECT_EQ(set_param(d(), values_, "mode", 2.0),
            "sample.mode: 2 is not a choice index in [0, 1] (slow, fast)");
  EXPECT_EQ(set_param(d(), values_, "mode", 0.5),
            "sample.mode: 0.5 is not a choice index in [0, 1] (slow, fast)");
}

TEST_F(Params, UnknownNameListsTheKnownOnes) {
  EXPECT_EQ(set_param(d(), values_, "gian", "1"),
            "sample: no parameter \"gian\"; it has gain, queue_ticks, frozen, mode");
}

TEST_F(Params, WhileActiveOnlyRuntimeParametersChange) {
  EXPECT_EQ(set_param(d(), values_, "queue_ticks", "6", ParamChange::kWhileActive),
            "sample.queue_ticks cannot change while the controller runs; it takes effect at "
            "configure");
  EXPECT_EQ(values_[1], 12.0);
  EXPECT_EQ(set_param(d(), values_, "gain", "20", ParamChange::kWhileActive), "");
  EXPECT_EQ(values_[0], 20.0);
}

TEST_F(Params, RefusesAValueVectorOfTheWrongSize) {
  std::vector<double> short_values(2, 0.0);
  EXPECT_EQ(set_param(d(), short_values, "gain", "1"),
            "sample: 2 parameter values given, the controller declares 4");
}

TEST_F(Params, FormatsValuesAsTheyAreWritten) {
  EXPECT_EQ(format_param_value(sample_.params[0], 0.25), "0.25");
  EXPECT_EQ(format_param_value(sample_.params[1], 12.0), "12");
  EXPECT_EQ(format_param_value(sample_.params[2], 1.0), "true");
  EXPECT_EQ(format_param_value(sample_.params[3], 0.0), "slow");
}

TEST_F(Params, TextRoundTripsThroughFormat) {
  const std::vector<double> chosen{37.125, 49.0, 1.0, 0.0};
  for (std::size_t i = 0; i < chosen.size(); ++i) {
    const std::string text = format_param_value(sample_.params[i], chosen[i]);
    EXPECT_EQ(set_param(d(), values_, sample_.params[i].name, text), "") << text;
  }
  EXPECT_EQ(values_, chosen);
}

TEST_F(Params, MarkdownTableHasARowPerParameter) {
  EXPECT_EQ(
      param_table_markdown(d()),
      "| key | type | default | range | unit | at runtime | meaning |\n"
      "|---|---|---|---|---|---|---|\n"
      "| `gain` | double | 10 | 0 .. 100 | V/(rad/s) | yes | proportional gain \\| escaped |\n"
      "| `queue_ticks` | int | 12 | 0 .. 50 | ticks | no | queue length |\n"
      "| `frozen` | bool | false | false, true |  | yes | freeze learning |\n"
      "| `mode` | enum | fast | `slow`, `fast` |  | yes | update rule |\n");
}

// The message the daemon's YAML layer passes on, from the real PI plugin's declarations.
TEST(ParamsOnPi, OutOfRangeGainNamesControllerParameterRangeAndUnit) {
  const std::array dirs{std::filesystem::path(JOINTD_PLUGIN_BUILD_DIR)};
  const ControllerPlugin pi = load_controller_plugin_by_name("pi", dirs);
  std::vector<double> values = default_param_values(pi.descriptor());
  EXPECT_EQ(set_param(pi.descriptor(), values, "kp", "120"),
            "pi.kp: 120 is outside [0, 100] V/(rad/s)");
  EXPECT_EQ(set_param(pi.descriptor(), values, "anti_windup", "conditional"), "");
  const std::string table = param_table_markdown(pi.descriptor());
  for (const char* name : {"kp", "ki", "output_limit", "anti_windup", "tracking_gain"}) {
    EXPECT_NE(table.find(std::string("| `") + name + "` |"), std::string::npos) << name;
  }
  // A limit may only be lowered while the controller runs (JOINTD_PARAM_LIMIT).
  EXPECT_NE(table.find("| `output_limit` | double | 24 | 0 .. 48 | V | yes, lowered only |"),
            std::string::npos)
      << table;
}

}  // namespace
}  // namespace jointd::loader
