// The parameter policy rule by rule: each test breaks one rule and checks that exactly that rule
// answers, with the words the YAML layer and the control socket pass on.
#include "param_policy.hpp"

#include <gtest/gtest.h>

#include <limits>

#include "sample_descriptor.hpp"

namespace jointd::loader {
namespace {

constexpr std::size_t kGain = 0;    // double [0, 100] V/(rad/s), runtime
constexpr std::size_t kQueue = 1;   // int [0, 50] ticks, fixed at configure
constexpr std::size_t kFrozen = 2;  // bool, runtime
constexpr std::size_t kMode = 3;    // enum slow, fast, runtime

constexpr ParamChange kConfigure = ParamChange::kAtConfigure;
constexpr ParamChange kRunning = ParamChange::kWhileActive;

class Policy : public ::testing::Test {
 protected:
  ParamPolicy policy(std::size_t index) const { return ParamPolicy(sample_.descriptor, index); }
  test::SampleDescriptor sample_;
};

TEST_F(Policy, AdmitsAValueThatKeepsEveryRule) {
  const ParamVerdict verdict = policy(kGain).admit(42.5, kRunning, 100.0);
  EXPECT_TRUE(verdict.admitted());
  EXPECT_EQ(verdict.broken, ParamRule::kNone);
  EXPECT_EQ(verdict.value, 42.5);
  EXPECT_EQ(verdict.problem, "");
}

TEST_F(Policy, RuntimeRuleRefusesAFixedParameterOnlyWhileRunning) {
  EXPECT_TRUE(policy(kQueue).admit(6.0, kConfigure).admitted());
  const ParamVerdict verdict = policy(kQueue).admit(6.0, kRunning);
  EXPECT_EQ(verdict.broken, ParamRule::kRuntime);
  EXPECT_EQ(verdict.problem,
            "sample.queue_ticks cannot change while the controller runs; it takes effect at "
            "configure");
  // Checked first: a value that breaks other rules too is refused for this one.
  EXPECT_EQ(policy(kQueue).admit("many", kRunning).broken, ParamRule::kRuntime);
  EXPECT_EQ(policy(kQueue).admit(1e9, kRunning).broken, ParamRule::kRuntime);
}

TEST_F(Policy, TypeRuleParsesTextAsTheDeclaredType) {
  EXPECT_EQ(policy(kGain).admit(" +1e1 ", kConfigure).value, 10.0);
  EXPECT_EQ(policy(kFrozen).admit("TRUE", kConfigure).value, 1.0);
  EXPECT_EQ(policy(kFrozen).admit("0", kConfigure).value, 0.0);
  EXPECT_EQ(policy(kMode).admit("slow", kConfigure).value, 0.0);
  const ParamVerdict number = policy(kGain).admit("12 V", kConfigure);
  EXPECT_EQ(number.broken, ParamRule::kType);
  EXPECT_EQ(number.problem, "sample.gain: \"12 V\" is not a number");
  EXPECT_EQ(policy(kFrozen).admit("yes", kConfigure).problem,
            "sample.frozen: \"yes\" is not a bool; use true, false, 1 or 0");
  EXPECT_EQ(policy(kMode).admit("medium", kRunning).problem,
            "sample.mode: \"medium\" is not one of slow, fast");
}

TEST_F(Policy, TypeRuleHoldsNumbersToTheDeclaredType) {
  const auto broken = [&](std::size_t index, double value) {
    return policy(index).admit(value, kConfigure).broken;
  };
  EXPECT_EQ(broken(kGain, std::numeric_limits<double>::quiet_NaN()), ParamRule::kType);
  EXPECT_EQ(broken(kQueue, 2.5), ParamRule::kType);
  EXPECT_EQ(broken(kQueue, 3.0), ParamRule::kNone);
  EXPECT_EQ(broken(kFrozen, 0.5), ParamRule::kType);
  EXPECT_EQ(broken(kMode, 1.0), ParamRule::kNone);
  EXPECT_EQ(broken(kMode, 0.5), ParamRule::kType);
  // An enum's index beyond its choices is a type error, not a range error.
  EXPECT_EQ(policy(kMode).admit(2.0, kConfigure).problem,
            "sample.mode: 2 is not a choice index in [0, 1] (slow, fast)");
  EXPECT_EQ(policy(kGain).admit(std::numeric_limits<double>::infinity(), kConfigure).problem,
            "sample.gain: inf is not a finite number");
}

TEST_F(Policy, RangeRuleIsInclusiveAndNamesTheUnit) {
  EXPECT_TRUE(policy(kGain).admit(0.0, kConfigure).admitted());
  EXPECT_TRUE(policy(kGain).admit(100.0, kConfigure).admitted());
  const ParamVerdict above = policy(kGain).admit("120", kConfigure);
  EXPECT_EQ(above.broken, ParamRule::kRange);
  EXPECT_EQ(above.problem, "sample.gain: 120 is outside [0, 100] V/(rad/s)");
  EXPECT_EQ(policy(kQueue).admit(-1.0, kConfigure).problem,
            "sample.queue_ticks: -1 is outside [0, 50] ticks");
}

TEST_F(Policy, LimitRuleOnlyLowersWhileRunning) {
  sample_.params[kGain].flags |= JOINTD_PARAM_LIMIT;
  EXPECT_TRUE(policy(kGain).admit(30.0, kRunning, 50.0).admitted());
  EXPECT_TRUE(policy(kGain).admit(50.0, kRunning, 50.0).admitted()) << "back to the configured";
  const ParamVerdict loosen = policy(kGain).admit(60.0, kRunning, 50.0);
  EXPECT_EQ(loosen.broken, ParamRule::kLimit);
  EXPECT_EQ(loosen.problem,
            "sample.gain: 60 would loosen the configured limit 50 V/(rad/s); a limit may only be "
            "tightened at runtime");
  // The range is checked before the limit; at configure the config sets the limit itself.
  EXPECT_EQ(policy(kGain).admit(120.0, kRunning, 50.0).broken, ParamRule::kRange);
  EXPECT_TRUE(policy(kGain).admit(60.0, kConfigure, 50.0).admitted());
  EXPECT_TRUE(policy(kGain).admit(60.0, kRunning).admitted()) << "no configured value known";
}

TEST_F(Policy, LimitRuleLeavesOtherParametersFree) {
  EXPECT_TRUE(policy(kGain).admit(60.0, kRunning, 50.0).admitted());
}

TEST_F(Policy, LimitMessageWithoutUnitHasNoTrailingSpace) {
  sample_.params[kGain].flags |= JOINTD_PARAM_LIMIT;
  sample_.params[kGain].unit = "";
  EXPECT_EQ(policy(kGain).admit(60.0, kRunning, 50.0).problem,
            "sample.gain: 60 would loosen the configured limit 50; a limit may only be tightened "
            "at runtime");
}

TEST(ParamChoices, ListsAnEnumsChoicesQuotedOrNot) {
  const test::SampleDescriptor sample;
  EXPECT_EQ(param_choice_count(sample.params[kMode]), 2u);
  EXPECT_EQ(param_choice_list(sample.params[kMode]), "slow, fast");
  EXPECT_EQ(param_choice_list(sample.params[kMode], "`"), "`slow`, `fast`");
}

}  // namespace
}  // namespace jointd::loader
