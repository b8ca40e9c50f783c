// The board protocol's codec: every message round-trips, scalings saturate and keep their
// sentinels, malformed frames are refused, error frames are read, and GuRoo's traffic at 250 Hz
// stays within half the bus at worst (stuff bits counted).
#include <gtest/gtest.h>
#include <linux/can/error.h>
#include <yaml-cpp/yaml.h>
#include <jointd/can/codec.hpp>
#include <jointd/hal/joint_map.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <vector>

namespace jointd::can {
namespace {

TEST(CanCodec, CommandRoundTripsOnEveryPageAndBoard) {
  for (std::uint8_t board = 0; board < kMaxBoards; ++board) {
    for (std::uint8_t page = 0; page < kMaxPages; ++page) {
      Command command;
      command.raw = {static_cast<std::int16_t>(-32767), 0, static_cast<std::int16_t>(1234 + board)};
      command.sequence = static_cast<std::uint8_t>(200 + board);
      command.flags = kCommandArm | kCommandDiagnosticsRequest;
      const can_frame frame = encode_command(board, page, command);
      EXPECT_EQ(frame.can_id, kCommandBase + page * kPageStride + board);
      EXPECT_EQ(frame.len, kCommandLength);
      Address at;
      Command back;
      ASSERT_TRUE(decode_command(frame, at, back));
      EXPECT_EQ(at.board, board);
      EXPECT_EQ(at.page, page);
      EXPECT_EQ(back.raw, command.raw);
      EXPECT_EQ(back.sequence, command.sequence);
      EXPECT_EQ(back.flags, command.flags);
      EXPECT_EQ(back.version, kProtocolVersion);
    }
  }
}

TEST(CanCodec, StatusPacksThreeEighteenBitPositionsWithSequenceAndFlags) {
  Status status;
  status.raw_position = {kPositionMax, -kPositionMax, kPositionSentinel};
  status.sequence = 0xA5;
  status.armed = true;
  status.fault = false;
  Address at;
  Status back;
  ASSERT_TRUE(decode_status(encode_status(4, 0, status), at, back));
  EXPECT_EQ(back.raw_position, status.raw_position);
  EXPECT_EQ(back.sequence, 0xA5);
  EXPECT_TRUE(back.armed);
  EXPECT_FALSE(back.fault);
  EXPECT_EQ(at.board, 4);

  status.raw_position = {-1, 1, 0};
  status.armed = false;
  status.fault = true;
  ASSERT_TRUE(decode_status(encode_status(5, 1, status), at, back));
  EXPECT_EQ(back.raw_position, status.raw_position);
  EXPECT_FALSE(back.armed);
  EXPECT_TRUE(back.fault);
  EXPECT_EQ(at.page, 1);
}

TEST(CanCodec, DiagnosticsAndHeartbeatRoundTrip) {
  Diagnostics diagnostics;
  diagnostics.raw_current = {encode_current(-1.5), encode_current(6.0), kCurrentSentinel};
  diagnostics.fault_bits = kFaultWatchdog | kFaultOverCurrent;
  diagnostics.raw_supply = encode_supply(48.0);
  Address at;
  Diagnostics back;
  ASSERT_TRUE(decode_diagnostics(encode_diagnostics(2, 1, diagnostics), at, back));
  EXPECT_EQ(back.raw_current, diagnostics.raw_current);
  EXPECT_EQ(back.fault_bits, diagnostics.fault_bits);
  EXPECT_DOUBLE_EQ(decode_supply(back.raw_supply), 48.0);
  EXPECT_TRUE(std::isnan(decode_current(back.raw_current[2])));

  const Heartbeat beat{kProtocolVersion, BoardKind::kServo, BoardState::kFaulted, kFaultEncoder};
  Heartbeat beat_back;
  const can_frame frame = encode_heartbeat(5, beat);
  EXPECT_EQ(frame.can_id, 0x705u);
  ASSERT_TRUE(decode_heartbeat(frame, at, beat_back));
  EXPECT_EQ(at.board, 5);
  EXPECT_EQ(beat_back.kind, BoardKind::kServo);
  EXPECT_EQ(beat_back.state, BoardState::kFaulted);
  EXPECT_EQ(beat_back.fault_bits, kFaultEncoder);
}

TEST(CanCodec, FootForcesPackFourThirteenBitCellsWithSequenceAndFault) {
  for (std::uint8_t board = 0; board < kMaxBoards; ++board) {
    FootForces forces;
    forces.raw = {0, kFootForceMax, kFootForceSentinel, static_cast<std::uint16_t>(1234 + board)};
    forces.sequence = static_cast<std::uint8_t>(250 + board);
    forces.fault = board % 2 == 1;
    const can_frame frame = encode_foot_forces(board, forces);
    EXPECT_EQ(frame.can_id, kFootForcesBase + board);
    EXPECT_EQ(frame.len, kFootForcesLength);
    EXPECT_EQ(classify(frame).kind, MessageKind::kFootForces);
    Address at;
    FootForces back;
    ASSERT_TRUE(decode_foot_forces(frame, at, back));
    EXPECT_EQ(at.board, board);
    EXPECT_EQ(back.raw, forces.raw);
    EXPECT_EQ(back.sequence, forces.sequence);
    EXPECT_EQ(back.fault, forces.fault);
  }
  // The layout of docs/can-protocol.md: cell 1 from bit 13, the sequence from bit 52, fault 63.
  FootForces one;
  one.raw = {0, 1, 0, 0};
  one.sequence = 0x81;
  one.fault = true;
  const can_frame frame = encode_foot_forces(2, one);
  std::uint64_t word = 0;
  for (int i = 7; i >= 0; --i) word = (word << 8) | frame.data[i];
  EXPECT_EQ(word, (1ULL << 13) | (0x81ULL << 52) | (1ULL << 63));
  // Reserved bits set, another length, an extended identifier: refused.
  can_frame reserved = frame;
  reserved.data[7] |= 0x10;
  Address at;
  FootForces back;
  EXPECT_FALSE(decode_foot_forces(reserved, at, back));
  can_frame short_frame = frame;
  short_frame.len = 7;
  EXPECT_FALSE(decode_foot_forces(short_frame, at, back));
  can_frame extended = frame;
  extended.can_id |= CAN_EFF_FLAG;
  EXPECT_FALSE(decode_foot_forces(extended, at, back));
  EXPECT_FALSE(decode_foot_forces(encode_heartbeat(2, Heartbeat{}), at, back));
}

TEST(CanCodec, FootForceScalingRoundsClampsAndKeepsTheSentinel) {
  EXPECT_EQ(encode_foot_force(42.31), 212);  // 0.2 N a count
  EXPECT_DOUBLE_EQ(decode_foot_force(212), 42.4);
  EXPECT_EQ(encode_foot_force(-3.0), 0);  // compression only
  EXPECT_EQ(encode_foot_force(5000.0), kFootForceMax);
  EXPECT_DOUBLE_EQ(decode_foot_force(kFootForceMax), 1638.0);
  EXPECT_EQ(encode_foot_force(std::nan("")), kFootForceSentinel);
  EXPECT_TRUE(std::isnan(decode_foot_force(kFootForceSentinel)));
}

TEST(CanCodec, ScalingsRoundSaturateAndKeepTheSentinel) {
  EXPECT_EQ(encode_volts(1.0), 500);
  EXPECT_EQ(encode_volts(-48.0), -24000);
  EXPECT_EQ(encode_volts(1e9), kCommandMax);
  EXPECT_EQ(encode_volts(-1e9), -kCommandMax);  // never the sentinel
  EXPECT_EQ(encode_volts(std::nan("")), kCommandSentinel);
  EXPECT_TRUE(std::isnan(decode_volts(kCommandSentinel)));
  EXPECT_NEAR(decode_volts(encode_volts(12.3456)), 12.3456, kVoltsPerCount / 2);
  EXPECT_NEAR(decode_servo_target(encode_servo_target(-0.98765)), -0.98765,
              kServoRadiansPerCount / 2);
  for (double q : {-2.6, -1.0, -1e-5, 0.0, 0.30001, 2.2, 2.6}) {
    EXPECT_NEAR(decode_position(encode_position(q)), q, kPositionRadiansPerCount / 2) << q;
  }
  EXPECT_EQ(encode_position(10.0), kPositionMax);
  EXPECT_EQ(encode_position(-10.0), -kPositionMax);
  EXPECT_EQ(encode_position(std::nan("")), kPositionSentinel);
  EXPECT_EQ(encode_supply(100.0), 254);
}

TEST(CanCodec, MalformedFramesAreRefused) {
  const can_frame good = encode_command(1, 0, Command{});
  Address at;
  Command command;
  ASSERT_TRUE(decode_command(good, at, command));

  can_frame frame = good;
  frame.len = 7;
  EXPECT_FALSE(decode_command(frame, at, command)) << "short";
  frame = good;
  frame.can_id |= CAN_EFF_FLAG;
  EXPECT_FALSE(decode_command(frame, at, command)) << "extended identifier";
  frame = good;
  frame.can_id |= CAN_RTR_FLAG;
  EXPECT_FALSE(decode_command(frame, at, command)) << "remote frame";
  frame = good;
  frame.can_id |= 1u << 24;
  EXPECT_FALSE(decode_command(frame, at, command)) << "bits beyond the 11-bit identifier";
  frame = good;
  frame.data[7] |= 0x08;
  EXPECT_FALSE(decode_command(frame, at, command)) << "reserved flag";
  frame = good;
  frame.can_id = kCommandBase + 2 * kPageStride;
  EXPECT_FALSE(decode_command(frame, at, command)) << "page 2";
  Status status;
  EXPECT_FALSE(decode_status(good, at, status)) << "a command is no status";

  can_frame beat = encode_heartbeat(0, Heartbeat{});
  beat.data[1] = 7;
  Heartbeat heartbeat;
  EXPECT_FALSE(decode_heartbeat(beat, at, heartbeat)) << "unknown board kind";
}

TEST(CanCodec, OtherVersionCommandsParseWithTheirVersion) {
  Command command;
  command.version = 2;
  Address at;
  Command back;
  ASSERT_TRUE(decode_command(encode_command(0, 0, command), at, back));
  EXPECT_EQ(back.version, 2);
}

TEST(CanCodec, ClassifiesByIdentifierAndFlags) {
  EXPECT_EQ(classify(encode_status(3, 1, Status{})).kind, MessageKind::kStatus);
  EXPECT_EQ(classify(encode_status(3, 1, Status{})).page, 1);
  EXPECT_EQ(classify(encode_diagnostics(15, 0, Diagnostics{})).board, 15);
  EXPECT_EQ(classify(encode_heartbeat(9, Heartbeat{})).kind, MessageKind::kHeartbeat);
  can_frame other{};
  other.can_id = 0x123;
  EXPECT_EQ(classify(other).kind, MessageKind::kUnknown);
  other.can_id = CAN_EFF_FLAG | kStatusBase;
  EXPECT_EQ(classify(other).kind, MessageKind::kUnknown);
  other.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  EXPECT_EQ(classify(other).kind, MessageKind::kError);
}

TEST(CanCodec, ErrorFramesSayBusOffRestartAndControllerState) {
  can_frame frame{};
  frame.can_id = CAN_ERR_FLAG | CAN_ERR_BUSOFF;
  frame.len = CAN_ERR_DLC;
  ErrorReport report;
  ASSERT_TRUE(decode_error(frame, report));
  EXPECT_TRUE(report.bus_off);
  EXPECT_FALSE(report.restarted);

  frame.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL | CAN_ERR_RESTARTED;
  frame.data[1] = CAN_ERR_CRTL_TX_PASSIVE | CAN_ERR_CRTL_RX_OVERFLOW;
  ASSERT_TRUE(decode_error(frame, report));
  EXPECT_TRUE(report.restarted);
  EXPECT_TRUE(report.error_passive);
  EXPECT_TRUE(report.controller_overflow);
  EXPECT_FALSE(report.back_to_active);

  frame.can_id = CAN_ERR_FLAG | CAN_ERR_CRTL;
  frame.data[1] = CAN_ERR_CRTL_ACTIVE;
  ASSERT_TRUE(decode_error(frame, report));
  EXPECT_TRUE(report.back_to_active);

  EXPECT_FALSE(decode_error(encode_status(0, 0, Status{}), report));
}

TEST(CanBusLoad, WorstCaseFrameLengths) {
  // 44 bits of frame overhead, stuffing over 34 + 8n bits, 3 bits of interframe space.
  EXPECT_EQ(worst_case_frame_bits(0), 55u);
  EXPECT_EQ(worst_case_frame_bits(4), 95u);
  EXPECT_EQ(worst_case_frame_bits(8), 135u);
}

// GuRoo's boards as config/hal/guroo.yaml maps them.
std::vector<BoardKind> guroo_boards() {
  const std::filesystem::path file =
      std::filesystem::path(JOINTD_SOURCE_DIR) / "config/hal/guroo.yaml";
  const YAML::Node root = YAML::LoadFile(file.string());
  const hal::HalConfig hal = hal::parse_hal_config({root["hal"], file.string()});
  std::vector<BoardKind> kinds(hal.boards, BoardKind::kDcMotor);
  for (const hal::JointInfo& joint : hal.joints) {
    if (joint.actuator == hal::ActuatorKind::kServo) kinds[joint.board] = BoardKind::kServo;
  }
  return kinds;
}

TEST(CanBusLoad, GurooAt250HzTakesAtMostHalfTheBus) {
  const std::vector<BoardKind> boards = guroo_boards();
  ASSERT_EQ(boards.size(), 6u);
  ASSERT_EQ(boards[5], BoardKind::kServo);
  const auto traffic = traffic_of(Schedule{boards, 250.0, 4, kHeartbeatPeriodS});
  EXPECT_DOUBLE_EQ(traffic[0].per_second, 7 * 250.0);  // five DC pages, two servo pages
  const double load = worst_case_load(traffic);
  std::printf("GuRoo worst-case bus load at 250 Hz, 1 Mbit/s: %.2f %%\n", 100 * load);
  EXPECT_LE(load, 0.50);
  // Every tick's exchange alone fits well inside one 4 ms period.
  const double exchange_s =
      (traffic[0].per_second + traffic[1].per_second) / 250.0 * worst_case_frame_bits(8) / kBitRate;
  EXPECT_LT(exchange_s, 0.004 / 2);
}

}  // namespace
}  // namespace jointd::can
