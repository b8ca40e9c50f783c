// The simulated boards' firmware rules, frame by frame: answers, arming, the watchdog, the frozen
// sequence and protocol-version latches, clearing, the safe outputs, and the injected faults.
#include <gtest/gtest.h>
#include <jointd/can_board_sim/board_simulator.hpp>
#include <jointd/hal/mock_backend.hpp>

#include <cmath>
#include <vector>

#include "can_test_support.hpp"

namespace jointd::can_board_sim {
namespace {

using can_test::guroo_hal;

class BoardSimulatorTest : public ::testing::Test {
 protected:
  void SetUp() override {
    node_ = guroo_hal("can_sim", "{can_sim: {inner: mock, watchdog_ticks: 2, freeze_limit: 3}}");
    const settings::ConfigSource source{node_, can_test::kGurooFile};
    hal_ = hal::parse_hal_config(source);
    plant_->configure(source);
    std::string why;
    ASSERT_TRUE(jointd::hal::arm_now(*plant_, why)) << why;
    boards_ = std::make_unique<BoardSimulator>(hal_, parse_board_settings(source), *plant_);
    knee_ = can_test::joint_index(*plant_, "l_knee_pitch");    // board 1, channel 0
    elbow_ = can_test::joint_index(*plant_, "r_elbow_pitch");  // board 5, channel 5
  }

  std::vector<can_frame> sent() {
    std::vector<can_frame> frames;
    can_frame frame{};
    while (boards_->transmit(frame)) frames.push_back(frame);
    return frames;
  }

  void command(std::uint8_t board, std::uint8_t page, std::uint8_t sequence, std::uint8_t flags,
               std::array<std::int16_t, 3> raw = {can::kCommandSentinel, can::kCommandSentinel,
                                                  can::kCommandSentinel},
               std::uint8_t version = can::kProtocolVersion) {
    can::Command c;
    c.raw = raw;
    c.sequence = sequence;
    c.flags = flags;
    c.version = version;
    boards_->receive(can::encode_command(board, page, c));
  }

  can::Status status_of(const std::vector<can_frame>& frames, std::uint8_t board,
                        std::uint8_t page) {
    for (const can_frame& frame : frames) {
      can::Address at;
      can::Status status;
      if (can::decode_status(frame, at, status) && at.board == board && at.page == page) {
        return status;
      }
    }
    ADD_FAILURE() << "no status of board " << int{board} << " page " << int{page};
    return {};
  }

  YAML::Node node_;
  hal::HalConfig hal_;
  std::unique_ptr<hal::Backend> plant_ = hal::make_mock_backend();
  std::unique_ptr<BoardSimulator> boards_;
  std::size_t knee_ = 0, elbow_ = 0;
};

TEST_F(BoardSimulatorTest, BootHeartbeatsAnnounceVersionAndKind) {
  const std::vector<can_frame> frames = sent();
  ASSERT_EQ(frames.size(), 6u);
  for (std::uint8_t b = 0; b < 6; ++b) {
    can::Address at;
    can::Heartbeat beat;
    ASSERT_TRUE(can::decode_heartbeat(frames[b], at, beat));
    EXPECT_EQ(at.board, b);
    EXPECT_EQ(beat.version, can::kProtocolVersion);
    EXPECT_EQ(beat.kind, b == 5 ? can::BoardKind::kServo : can::BoardKind::kDcMotor);
    EXPECT_EQ(beat.state, can::BoardState::kDisarmed);
  }
}

TEST_F(BoardSimulatorTest, EachCommandPageIsAnsweredWithItsPositionsAndSequence) {
  sent();
  command(5, 1, 42, 0);
  can_frame malformed = can::encode_command(5, 0, can::Command{});
  malformed.len = 6;
  boards_->receive(malformed);
  EXPECT_EQ(boards_->board(5).commands, 1u);
  EXPECT_EQ(boards_->board(5).refused, 1u) << "counted, not answered";
  const std::vector<can_frame> frames = sent();
  ASSERT_EQ(frames.size(), 1u);
  const can::Status status = status_of(frames, 5, 1);
  EXPECT_EQ(status.sequence, 42);
  EXPECT_FALSE(status.armed);
  EXPECT_FALSE(status.fault);
  EXPECT_NEAR(can::decode_position(status.raw_position[2]),
              boards_->plant().joints[elbow_].position, can::kPositionRadiansPerCount);
}

TEST_F(BoardSimulatorTest, DrivesOutputsOnlyWhileArmed) {
  sent();
  command(1, 0, 1, 0, {can::encode_volts(12.0), 0, 0});  // disarmed: ignored
  boards_->advance();
  EXPECT_EQ(boards_->plant().joints[knee_].velocity, 0.0);
  sent();
  command(1, 0, 2, can::kCommandArm, {can::encode_volts(12.0), 0, 0});
  EXPECT_TRUE(status_of(sent(), 1, 0).armed);
  EXPECT_TRUE(boards_->board(1).armed);
  boards_->advance();
  EXPECT_GT(boards_->plant().joints[knee_].velocity, 0.0);
}

TEST_F(BoardSimulatorTest, WatchdogLatchesAnArmedBoardAfterTwoPeriodsWithoutCommands) {
  command(1, 0, 1, can::kCommandArm, {can::encode_volts(12.0), 0, 0});
  boards_->advance();
  EXPECT_TRUE(boards_->board(1).armed);
  boards_->advance();  // the second period without a command
  EXPECT_FALSE(boards_->board(1).armed);
  EXPECT_EQ(boards_->board(1).latched, can::kFaultWatchdog);
  EXPECT_EQ(boards_->board(0).latched, 0) << "a disarmed board needs no commands";
  const double moving = boards_->plant().joints[knee_].velocity;
  for (int i = 0; i < 50; ++i) boards_->advance();
  EXPECT_LT(std::abs(boards_->plant().joints[knee_].velocity), 0.01 * moving) << "drive off";

  sent();
  command(1, 0, 2, can::kCommandArm | can::kCommandClearFault);
  const can::Status cleared = status_of(sent(), 1, 0);
  EXPECT_FALSE(cleared.fault);
  EXPECT_FALSE(cleared.armed) << "clearing never arms in the same frame";
  command(1, 0, 3, can::kCommandArm);
  EXPECT_TRUE(status_of(sent(), 1, 0).armed);
}

TEST_F(BoardSimulatorTest, AFrozenSequenceLatchesUntilItMovesAgain) {
  for (int i = 0; i < 3; ++i) command(2, 0, 9, can::kCommandArm);
  EXPECT_EQ(boards_->board(2).latched, can::kFaultSequenceFrozen);
  sent();
  command(2, 0, 9, can::kCommandClearFault);
  EXPECT_TRUE(status_of(sent(), 2, 0).fault) << "still frozen: the latch stays";
  command(2, 0, 10, can::kCommandClearFault);
  EXPECT_FALSE(status_of(sent(), 2, 0).fault);
}

TEST_F(BoardSimulatorTest, ACommandOfAnotherProtocolVersionLatches) {
  command(0, 0, 1, can::kCommandArm, {0, 0, 0}, 2);
  EXPECT_EQ(boards_->board(0).latched, can::kFaultProtocol);
  EXPECT_FALSE(boards_->board(0).armed);
}

TEST_F(BoardSimulatorTest, AServoHoldsWhereItWasWhenItsBoardLeavesArmed) {
  command(5, 1, 1, can::kCommandArm, {0, 0, can::encode_servo_target(2.0)});
  for (int i = 0; i < 10; ++i) {
    command(5, 1, static_cast<std::uint8_t>(2 + i), can::kCommandArm,
            {0, 0, can::encode_servo_target(2.0)});
    boards_->advance();
  }
  const double reached = boards_->plant().joints[elbow_].position;
  EXPECT_GT(reached, 1.27 + 0.1);
  command(5, 1, 20, 0);  // disarmed
  for (int i = 0; i < 50; ++i) boards_->advance();
  EXPECT_NEAR(boards_->plant().joints[elbow_].position, reached, 1e-9);
}

TEST_F(BoardSimulatorTest, DiagnosticsOnRequest) {
  sent();
  command(1, 0, 1, can::kCommandArm | can::kCommandDiagnosticsRequest,
          {can::encode_volts(10.0), 0, 0});
  boards_->advance();
  command(1, 0, 2, can::kCommandArm | can::kCommandDiagnosticsRequest,
          {can::encode_volts(10.0), 0, 0});
  const std::vector<can_frame> frames = sent();
  ASSERT_EQ(frames.size(), 4u);  // two statuses, two diagnostics
  can::Address at;
  can::Diagnostics diagnostics;
  ASSERT_TRUE(can::decode_diagnostics(frames[3], at, diagnostics));
  EXPECT_NEAR(can::decode_current(diagnostics.raw_current[0]),
              boards_->plant().joints[knee_].current, can::kAmpsPerCount);
  EXPECT_GT(can::decode_current(diagnostics.raw_current[0]), 0.0);
  EXPECT_DOUBLE_EQ(can::decode_supply(diagnostics.raw_supply), 48.0);
}

TEST_F(BoardSimulatorTest, InjectedReplyFaults) {
  sent();
  boards_->inject(Fault{FaultKind::kSilence, 3, 2});
  command(3, 0, 1, 0);
  EXPECT_TRUE(sent().empty());
  boards_->advance();
  boards_->advance();
  command(3, 0, 2, 0);
  EXPECT_EQ(sent().size(), 1u) << "silence over";

  boards_->inject(Fault{FaultKind::kCorruptFrames, 3, 1});
  command(3, 0, 3, 0);
  const std::vector<can_frame> corrupt = sent();
  ASSERT_EQ(corrupt.size(), 1u);
  can::Address at;
  can::Status status;
  EXPECT_FALSE(can::decode_status(corrupt[0], at, status));
  boards_->advance();

  boards_->inject(Fault{FaultKind::kLateReplies, 3, 1, 2});
  command(3, 0, 4, 0);
  EXPECT_TRUE(sent().empty());
  boards_->advance();
  EXPECT_TRUE(sent().empty());
  boards_->advance();
  EXPECT_EQ(status_of(sent(), 3, 0).sequence, 4) << "two periods late";

  command(3, 0, 5, 0);
  sent();
  boards_->inject(Fault{FaultKind::kFrozenSequence, 3, 5});
  command(3, 0, 6, 0);
  EXPECT_EQ(status_of(sent(), 3, 0).sequence, 5) << "echo frozen at the last sequence";
}

TEST_F(BoardSimulatorTest, BusOffStopsEverythingAndEndsWithARestart) {
  command(0, 0, 1, can::kCommandArm);
  sent();
  boards_->inject(Fault{FaultKind::kBusOff, 0, 3});
  ASSERT_TRUE(boards_->bus_off());
  command(0, 0, 2, can::kCommandArm);
  std::vector<can_frame> frames = sent();
  ASSERT_EQ(frames.size(), 1u) << "only the controller's error frame";
  can::ErrorReport report;
  ASSERT_TRUE(can::decode_error(frames[0], report));
  EXPECT_TRUE(report.bus_off);
  for (int i = 0; i < 3; ++i) boards_->advance();
  EXPECT_EQ(boards_->board(0).latched, can::kFaultWatchdog) << "the commands stopped";
  frames = sent();
  ASSERT_FALSE(frames.empty());
  ASSERT_TRUE(can::decode_error(frames.back(), report));
  EXPECT_TRUE(report.restarted);
}

}  // namespace
}  // namespace jointd::can_board_sim
