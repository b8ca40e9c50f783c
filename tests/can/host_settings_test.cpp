// `hal.socketcan` read through its declared fields, with the rules the declaration cannot say:
// the interface required for socketcan and refused for can_sim, reply_timeout_s's default from the
// period, arm_timeout_s at least the period, a velocity filter above 0.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <jointd/socketcan/host_settings.hpp>

#include <string>

namespace jointd::socketcan {
namespace {

HostSettings parse(const std::string& hal, bool with_interface) {
  const YAML::Node node = YAML::Load(hal);
  return parse_host_settings(settings::ConfigSource{node, "robot.yaml"}, with_interface);
}

// The message parse_host_settings refuses `hal` with ("" if it does not).
std::string refusal(const std::string& hal, bool with_interface) {
  try {
    parse(hal, with_interface);
  } catch (const settings::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(HostSettings, EveryKeyIsReadAndAbsentOnesKeepTheirDefaults) {
  const HostSettings s = parse(
      "{period_s: 0.004, socketcan: {interface: can1, stale_limit_ticks: 2, velocity_filter: 0.25,"
      " diagnostics_every_ticks: 8, resync_ticks: 5, auto_rearm: false, arm_timeout_s: 2}}",
      true);
  EXPECT_EQ(s.interface, "can1");
  EXPECT_EQ(s.reply_timeout_s, 0.0015);
  EXPECT_EQ(s.stale_limit_ticks, 2u);
  EXPECT_EQ(s.velocity_filter, 0.25);
  EXPECT_EQ(s.diagnostics_every_ticks, 8u);
  EXPECT_EQ(s.resync_ticks, 5u);
  EXPECT_FALSE(s.auto_rearm);
  EXPECT_EQ(s.arm_timeout_s, 2.0);
}

TEST(HostSettings, TheReplyTimeoutDefaultsToThePeriodWhenShorter) {
  EXPECT_EQ(parse("{period_s: 0.001}", false).reply_timeout_s, 0.001);
  EXPECT_EQ(parse("{period_s: 0.004}", false).reply_timeout_s, 0.0015);
  EXPECT_EQ(parse("{period_s: 0.001, socketcan: {reply_timeout_s: 0.003}}", false).reply_timeout_s,
            0.003);
}

TEST(HostSettings, SocketcanNeedsANamedInterface) {
  EXPECT_NE(refusal("{period_s: 0.004, socketcan: {resync_ticks: 2}}", true)
                .find("hal.socketcan.interface: missing (expected a text)"),
            std::string::npos);
  EXPECT_NE(refusal("{period_s: 0.004, socketcan: {interface: ''}}", true)
                .find("hal.socketcan.interface: expected a CAN interface name, found ''"),
            std::string::npos);
}

TEST(HostSettings, CanSimRefusesAnInterface) {
  const std::string why = refusal("{period_s: 0.004, socketcan: {interface: can0}}", false);
  EXPECT_NE(why.find("hal.socketcan.interface: unknown key (expected one of: reply_timeout_s, "
                     "stale_limit_ticks, velocity_filter, diagnostics_every_ticks, resync_ticks, "
                     "auto_rearm, arm_timeout_s)"),
            std::string::npos)
      << why;
  EXPECT_NE(refusal("{period_s: 0.004, socketcan: {interfase: can0}}", true)
                .find("unknown key (expected one of: interface, reply_timeout_s,"),
            std::string::npos);
}

TEST(HostSettings, TheArmTimeoutIsAtLeastThePeriod) {
  EXPECT_NE(
      refusal("{period_s: 0.004, socketcan: {arm_timeout_s: 0.001}}", false)
          .find("hal.socketcan.arm_timeout_s: expected a number in [0.004, 60], found '0.001'"),
      std::string::npos);
  EXPECT_NE(refusal("{period_s: 0.004, socketcan: {arm_timeout_s: 61}}", false)
                .find("expected a number in [0.004, 60], found '61'"),
            std::string::npos);
  EXPECT_EQ(parse("{period_s: 0.004, socketcan: {arm_timeout_s: 0.004}}", false).arm_timeout_s,
            0.004);
}

TEST(HostSettings, TheVelocityFilterIsAboveZero) {
  EXPECT_NE(refusal("{period_s: 0.004, socketcan: {velocity_filter: 0}}", false)
                .find("hal.socketcan.velocity_filter: expected a filter gain above 0"),
            std::string::npos);
  EXPECT_NE(refusal("{period_s: 0.004, socketcan: {velocity_filter: 1.5}}", false)
                .find("expected a number in [0, 1], found '1.5'"),
            std::string::npos);
}

}  // namespace
}  // namespace jointd::socketcan
