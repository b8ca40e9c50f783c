// `hal.socketcan` read through its declared fields, with the rules the declaration cannot say:
// the interface required for socketcan and refused for can_sim, reply_timeout_s's default from the
// period, arm_timeout_s at least the period, a velocity filter above 0.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <jointd/can/codec.hpp>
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
      " diagnostics_every_ticks: 8, resync_ticks: 5, max_rearms: 0, rearm_window_s: 10,"
      " arm_timeout_s: 2, bitrate: 500000, reply_margin_s: 0.001, max_joint_speed_rad_s: 5,"
      " position_tolerance_rad: 0.02}}",
      true);
  EXPECT_EQ(s.interface, "can1");
  EXPECT_EQ(s.reply_timeout_s, 0.0015);
  EXPECT_EQ(s.stale_limit_ticks, 2u);
  EXPECT_EQ(s.velocity_filter, 0.25);
  EXPECT_EQ(s.diagnostics_every_ticks, 8u);
  EXPECT_EQ(s.resync_ticks, 5u);
  EXPECT_EQ(s.max_rearms, 0u);
  EXPECT_EQ(s.rearm_window_s, 10.0);
  EXPECT_EQ(s.arm_timeout_s, 2.0);
  EXPECT_EQ(s.bitrate, 500000u);
  EXPECT_EQ(s.reply_margin_s, 0.001);
  EXPECT_EQ(s.max_joint_speed_rad_s, 5.0);
  EXPECT_EQ(s.position_tolerance_rad, 0.02);
}

TEST(HostSettings, FootSensorBoardsAreDeclaredWithTheirCells) {
  const HostSettings s = parse(
      "{period_s: 0.004, socketcan: {feet: ["
      "{name: l_foot, board: 0, cells: [[0.11, 0.04, -0.07], [0.11, -0.04, -0.07],"
      " [-0.05, 0.04, -0.07], [-0.05, -0.04, -0.07]]},"
      "{name: r_foot, link: r_sole, board: 1, cells: [[0, 0, 0]]}]}}",
      false);
  ASSERT_EQ(s.feet.size(), 2u);
  EXPECT_EQ(s.feet[0].board, 0u);
  EXPECT_EQ(s.feet[0].info.name, "l_foot");
  EXPECT_EQ(s.feet[0].info.link, "l_foot");  // the name when no link is given
  EXPECT_EQ(s.feet[0].info.cells, 4u);
  EXPECT_EQ(s.feet[0].info.cell_position[3], (std::array<double, 3>{-0.05, -0.04, -0.07}));
  EXPECT_DOUBLE_EQ(s.feet[0].info.cell_limit, 1638.0);  // the frame's full scale
  EXPECT_EQ(s.feet[1].board, 1u);
  EXPECT_EQ(s.feet[1].info.link, "r_sole");
  EXPECT_EQ(s.feet[1].info.cells, 1u);
  EXPECT_TRUE(parse("{period_s: 0.004}", false).feet.empty());
}

TEST(HostSettings, FootSensorBoardsAreCheckedWhereTheyAreWritten) {
  const auto foot = [](const std::string& entry) {
    return refusal("{period_s: 0.004, socketcan: {feet: [" + entry + "]}}", false);
  };
  EXPECT_NE(foot("{name: l_foot, board: 16, cells: [[0, 0, 0]]}")
                .find("hal.socketcan.feet[0].board: expected an integer 0..15, found '16'"),
            std::string::npos);
  EXPECT_NE(foot("{name: l_foot, board: 0, cells: []}")
                .find("hal.socketcan.feet[0].cells: expected 1 to 4 cells"),
            std::string::npos);
  EXPECT_NE(
      foot("{name: l_foot, board: 0, cells: [[0, 0]]}").find("hal.socketcan.feet[0].cells[0]"),
      std::string::npos);
  EXPECT_NE(foot("{name: l_foot, board: 0, cells: [[0, 0, 0]]},"
                 "{name: r_foot, board: 0, cells: [[0, 0, 0]]}")
                .find("hal.socketcan.feet[1].board: a second foot on this board"),
            std::string::npos);
  EXPECT_NE(foot("{name: l_foot, board: 0, pads: 4, cells: [[0, 0, 0]]}")
                .find("hal.socketcan.feet[0].pads: unknown key"),
            std::string::npos);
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
  EXPECT_NE(why.find("hal.socketcan.interface: unknown key (expected one of: bitrate, "
                     "reply_timeout_s, reply_margin_s, stale_limit_ticks, velocity_filter, "
                     "diagnostics_every_ticks, resync_ticks, max_rearms, rearm_window_s, "
                     "arm_timeout_s, max_joint_speed_rad_s, position_tolerance_rad, "
                     "foot_silent_limit_ticks, feet)"),
            std::string::npos)
      << why;
  EXPECT_NE(
      refusal("{period_s: 0.004, socketcan: {interfase: can0}}", true)
          .find("unknown key (did you mean 'interface'?) (expected one of: interface, bitrate,"),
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

// GuRoo's board map: five DC boards of one page, the servo board of two.
hal::HalConfig guroo(double period_s = 0.004) {
  hal::HalConfig hal;
  hal.period_s = period_s;
  hal.boards = 6;
  for (std::uint8_t b = 0; b < 5; ++b)
    for (std::uint8_t c = 0; c < 3; ++c)
      hal.joints.push_back({"", hal::ActuatorKind::kDcMotor, b, c});
  for (std::uint8_t c = 0; c < 6; ++c) hal.joints.push_back({"", hal::ActuatorKind::kServo, 5, c});
  return hal;
}

TEST(ReplyDeadline, TheExchangesBusTimeIsItsFramesWorstCaseBitsAtTheBitRate) {
  // 7 pages: 7 commands and 7 statuses of 135 bits, 6 heartbeats of 95 that may go first,
  // and a diagnostics reply of 135 when one is asked.
  EXPECT_EQ(can::worst_case_frame_bits(8), 135u);
  EXPECT_EQ(can::worst_case_frame_bits(4), 95u);
  EXPECT_NEAR(exchange_bus_time_s(guroo(), 1'000'000, false, 0), (14 * 135 + 6 * 95) * 1e-6, 1e-12);
  EXPECT_NEAR(exchange_bus_time_s(guroo(), 1'000'000, true, 0), (15 * 135 + 6 * 95) * 1e-6, 1e-12);
  EXPECT_NEAR(exchange_bus_time_s(guroo(), 500'000, true, 0), 2 * (15 * 135 + 6 * 95) * 1e-6,
              1e-12);
  // Two foot sensor boards: a foot forces frame of 135 bits each.
  EXPECT_NEAR(exchange_bus_time_s(guroo(), 1'000'000, true, 2), (17 * 135 + 6 * 95) * 1e-6, 1e-12);
}

TEST(ReplyDeadline, IsTheBusTimePlusTheMarginWhenLongerThanTheMinimum) {
  const HostSettings defaults = parse("{period_s: 0.004}", false);
  // 2.46 ms of bus time + 0.5 ms: longer than the 1.5 ms minimum, and within the 4 ms period.
  EXPECT_NEAR(reply_deadline_s(defaults, guroo(), false), 2.46e-3 + 0.5e-3, 1e-12);
  EXPECT_NEAR(reply_deadline_s(defaults, guroo(), true), 2.595e-3 + 0.5e-3, 1e-12);
  EXPECT_LT(reply_deadline_s(defaults, guroo(), true), 0.004);
  const HostSettings patient =
      parse("{period_s: 0.004, socketcan: {reply_timeout_s: 0.0035}}", false);
  EXPECT_EQ(reply_deadline_s(patient, guroo(), true), 0.0035);
}

TEST(ReplyDeadline, ABitRateTooSlowForThePeriodIsRefused) {
  const YAML::Node node = YAML::Load("{period_s: 0.004, socketcan: {bitrate: 500000}}");
  const settings::ConfigSource source{node, "robot.yaml"};
  const HostSettings slow = parse_host_settings(source, false);
  try {
    check_exchange_fits(source, slow, guroo());
    FAIL() << "500 kbit/s accepted for GuRoo at 250 Hz";
  } catch (const settings::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("hal.socketcan.bitrate: the worst-case exchange takes "
                                         "5.190 ms of bus time at 500000 bit/s"),
              std::string::npos)
        << e.what();
  }
  EXPECT_NO_THROW(check_exchange_fits(source, slow, guroo(0.008)));
}

}  // namespace
}  // namespace jointd::socketcan
