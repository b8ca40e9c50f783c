// The daemon's side and the boards' side of the protocol together, in lockstep over the mock
// plant (the can_sim backend): arming synchronises, the state read over CAN is the plant's, every
// injected fault brings every joint to the safe state within 2 ticks and the robot back after
// recovery, and the bus load of the traffic actually sent stays within half the bus.
#include <gtest/gtest.h>
#include <jointd/can_board_sim/can_sim_backend.hpp>
#include <jointd/hal/mock_backend.hpp>

#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include "can_test_support.hpp"

namespace jointd::can_board_sim {
namespace {

using socketcan::HostEvent;
using socketcan::HostMode;

hal::Registry plants() {
  hal::Registry registry;
  registry.add("mock", [] { return hal::make_mock_backend(); });
  return registry;
}

class CanSimTest : public ::testing::Test {
 protected:
  void configure(const std::string& host = "{}") {
    node_ = can_test::guroo_hal("can_sim", "{can_sim: {inner: mock}, socketcan: " + host + "}");
    backend_->configure({node_, can_test::kGurooFile});
    frame_ = std::make_unique<can_test::Frame>(*backend_);
    commands_.assign(backend_->joints().size(), 0.0);
    knee_ = can_test::joint_index(*backend_, "l_knee_pitch");
  }
  void SetUp() override { configure(); }

  void arm() {
    std::string why;
    ASSERT_TRUE(jointd::hal::arm_now(*backend_, why)) << why;
  }

  // One daemon tick: read, write, advance.
  void tick() {
    backend_->read(frame_->frame);
    backend_->write(hal::CommandFrame{commands_});
    backend_->advance();
  }

  // Every board's outputs off (DC) or holding (servos).
  bool all_safe() const {
    for (std::size_t b = 0; b < backend_->boards().board_count(); ++b) {
      if (backend_->boards().board(b).armed) return false;
    }
    return true;
  }
  bool all_armed() const {
    for (std::size_t b = 0; b < backend_->boards().board_count(); ++b) {
      if (!backend_->boards().board(b).armed) return false;
    }
    return true;
  }

  std::vector<HostEvent> events() {
    std::vector<HostEvent> all;
    backend_->drain_events([&](const HostEvent& e) { all.push_back(e); });
    return all;
  }

  const hal::Registry registry_ = plants();
  std::unique_ptr<CanSimBackend> backend_ = make_can_sim_backend(registry_, false);
  YAML::Node node_;
  std::unique_ptr<can_test::Frame> frame_;
  std::vector<double> commands_;
  std::size_t knee_ = 0;
};

TEST_F(CanSimTest, StartsDisarmedAndArmsAfterSynchronising) {
  EXPECT_EQ(backend_->mode(), HostMode::kDisarmed);
  EXPECT_FALSE(all_armed());
  arm();
  EXPECT_EQ(backend_->mode(), HostMode::kArmed);
  backend_->read(frame_->frame);
  for (const hal::BoardHealth& board : frame_->boards) {
    EXPECT_TRUE(board.online);
    EXPECT_EQ(board.fault_bits, 0u);
  }
  for (const hal::JointState& joint : frame_->joints) EXPECT_TRUE(joint.valid);
  tick();
  EXPECT_TRUE(all_armed()) << "the first armed commands arm every board";
}

TEST_F(CanSimTest, TheStateReadOverCanIsThePlantsOneTickLater) {
  arm();
  commands_[knee_] = 12.0;
  double plant_position = 0, plant_velocity = 0;
  for (int i = 0; i < 100; ++i) {
    plant_position = backend_->boards().plant().joints[knee_].position;
    plant_velocity = backend_->boards().plant().joints[knee_].velocity;
    tick();
  }
  backend_->read(frame_->frame);
  // The reply to the last command carried the position measured before the last step.
  EXPECT_NEAR(frame_->joints[knee_].position, plant_position, can::kPositionRadiansPerCount);
  EXPECT_NEAR(frame_->joints[knee_].velocity, plant_velocity, 0.02 * plant_velocity);
  EXPECT_GT(plant_velocity, 0.5);
}

TEST_F(CanSimTest, CurrentsComeWithTheDiagnosticsRoundRobin) {
  configure("{diagnostics_every_ticks: 1}");
  arm();
  commands_[knee_] = 12.0;
  for (int i = 0; i < 7; ++i) tick();  // every board page asked once
  backend_->read(frame_->frame);
  // The mock's current while it speeds up: 6 A at the step, decaying with its 20 ms lag.
  EXPECT_GT(frame_->joints[knee_].current, 0.5);
  EXPECT_LT(frame_->joints[knee_].current, 6.0);
}

TEST_F(CanSimTest, CommandsAreClampedToTheJointLimitsBeforeEncoding) {
  arm();
  commands_[knee_] = 1e6;
  tick();
  // The board got the limit, not the protocol's largest voltage: as a mock stepped at the limit.
  auto reference = hal::make_mock_backend();
  reference->configure({node_, can_test::kGurooFile});
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*reference, why));
  can_test::Frame frame(*reference);
  std::vector<double> at_limit(reference->joints().size(), 0.0);
  at_limit[knee_] = backend_->joints()[knee_].command_limit;
  reference->write({at_limit});
  reference->advance();
  reference->read(frame.frame);
  EXPECT_NEAR(backend_->boards().plant().joints[knee_].velocity, frame.joints[knee_].velocity,
              1e-3 * frame.joints[knee_].velocity);
  EXPECT_GT(frame.joints[knee_].velocity, 0.0);
}

struct FaultCase {
  const char* name;
  Fault fault;
  std::uint32_t why;  // a fault bit the host reports
};

class CanSimFaultTest : public CanSimTest, public ::testing::WithParamInterface<FaultCase> {};

TEST_P(CanSimFaultTest, EveryJointSafeWithinTwoTicksAndBackAfterRecovery) {
  const FaultCase& c = GetParam();
  arm();
  commands_[knee_] = 6.0;
  for (int i = 0; i < 20; ++i) tick();
  ASSERT_TRUE(all_armed());
  events();

  backend_->boards().inject(c.fault);
  int safe_after = -1, back_after = -1;
  bool reported = false;
  for (int t = 1; t <= 60; ++t) {
    tick();
    backend_->read(frame_->frame);
    for (const hal::BoardHealth& board : frame_->boards)
      reported |= (board.fault_bits & c.why) != 0;
    if (safe_after < 0 && all_safe()) safe_after = t;
    if (safe_after > 0 && back_after < 0 && backend_->mode() == HostMode::kArmed) back_after = t;
  }
  std::printf("%-22s safe after %d ticks, armed again %d ticks after the fault began (%u long)\n",
              c.name, safe_after, back_after, c.fault.duration_ticks);
  ASSERT_GT(safe_after, 0) << c.name << ": never safe";
  EXPECT_LE(safe_after, 2) << c.name;
  EXPECT_TRUE(reported) << c.name << ": health never named the cause";
  EXPECT_EQ(backend_->mode(), HostMode::kArmed) << c.name << ": not back after recovery";
  EXPECT_TRUE(all_armed()) << c.name;
  EXPECT_EQ(backend_->counters().recoveries, 1u);
  bool logged_safe = false, logged_recovery = false;
  int safe_lines = 0;
  for (const HostEvent& e : events()) {
    safe_lines += e.kind == HostEvent::Kind::kSafeState;
    // The board's own bits come with its diagnostics, right after.
    logged_safe |=
        (e.kind == HostEvent::Kind::kSafeState || e.kind == HostEvent::Kind::kBoardFaults) &&
        (e.bits & c.why);
    logged_recovery |= e.kind == HostEvent::Kind::kRecovered && e.bits == 1;  // re-arm 1 of 3
  }
  EXPECT_TRUE(logged_safe) << c.name;
  EXPECT_TRUE(logged_recovery) << c.name;
  EXPECT_EQ(safe_lines, 1) << c.name << ": one line for the fault, not one per board";
  backend_->read(frame_->frame);
  for (const hal::JointState& joint : frame_->joints) EXPECT_TRUE(joint.valid) << c.name;
}

INSTANTIATE_TEST_SUITE_P(
    Faults, CanSimFaultTest,
    ::testing::Values(
        FaultCase{"silence", Fault{FaultKind::kSilence, 2, 10}, socketcan::kHostLost},
        FaultCase{"late", Fault{FaultKind::kLateReplies, 1, 10, 3}, socketcan::kHostLost},
        FaultCase{"corrupt", Fault{FaultKind::kCorruptFrames, 0, 10}, socketcan::kHostLost},
        FaultCase{"frozen_echo", Fault{FaultKind::kFrozenSequence, 3, 10}, socketcan::kHostLost},
        FaultCase{"over_current", Fault{FaultKind::kLatch, 4, 10, 1, can::kFaultOverCurrent},
                  can::kFaultOverCurrent},
        FaultCase{"servo_board_encoder", Fault{FaultKind::kLatch, 5, 10, 1, can::kFaultEncoder},
                  socketcan::kHostBoardFault},
        FaultCase{"bus_off", Fault{FaultKind::kBusOff, 0, 10}, socketcan::kHostBusOff},
        // Ended by `ip link set down/up`: no restart frame, the boards' answers tell.
        FaultCase{"bus_off_then_down_up", Fault{FaultKind::kBusOffQuiet, 0, 10},
                  socketcan::kHostBusOff},
        FaultCase{"interface_down_up", Fault{FaultKind::kLinkDown, 0, 10},
                  socketcan::kHostNetworkDown}),
    [](const ::testing::TestParamInfo<FaultCase>& info) { return std::string(info.param.name); });

TEST_F(CanSimTest, ErrorPassiveIsAWarningNotAStop) {
  arm();
  for (int i = 0; i < 5; ++i) tick();
  events();
  backend_->boards().inject(Fault{FaultKind::kErrorPassive, 0, 5});
  tick();
  backend_->read(frame_->frame);
  EXPECT_TRUE(frame_->boards[0].fault_bits & socketcan::kHostErrorPassive);
  EXPECT_TRUE(all_armed());
  for (int i = 0; i < 10; ++i) tick();
  backend_->read(frame_->frame);
  EXPECT_EQ(frame_->boards[0].fault_bits, 0u);
  EXPECT_EQ(backend_->mode(), HostMode::kArmed);
  std::vector<HostEvent::Kind> kinds;
  for (const HostEvent& e : events()) kinds.push_back(e.kind);
  EXPECT_EQ(kinds, (std::vector<HostEvent::Kind>{HostEvent::Kind::kBusWarning,
                                                 HostEvent::Kind::kBackToActive}));
}

TEST_F(CanSimTest, WithAStaleLimitOfTwoOneLostReplyIsNoFault) {
  configure("{stale_limit_ticks: 2}");
  arm();
  for (int i = 0; i < 5; ++i) tick();
  backend_->boards().inject(Fault{FaultKind::kSilence, 1, 1});
  tick();
  backend_->read(frame_->frame);
  EXPECT_FALSE(frame_->joints[knee_].valid);
  EXPECT_EQ(frame_->boards[1].stale_ticks, 1u);
  EXPECT_EQ(frame_->boards[1].frames_lost, 1u);
  tick();
  backend_->read(frame_->frame);
  EXPECT_TRUE(frame_->joints[knee_].valid);
  EXPECT_EQ(backend_->mode(), HostMode::kArmed);
  EXPECT_TRUE(all_armed());
}

TEST_F(CanSimTest, WithMaxRearmsZeroAFaultLatchesUntilArmed) {
  configure("{max_rearms: 0}");
  arm();
  for (int i = 0; i < 5; ++i) tick();
  backend_->boards().inject(Fault{FaultKind::kSilence, 0, 5});
  for (int i = 0; i < 30; ++i) tick();
  EXPECT_EQ(backend_->mode(), HostMode::kLatched);
  EXPECT_EQ(backend_->drives(), hal::Drives::kLatched);
  EXPECT_TRUE(all_safe());
  arm();
  tick();
  EXPECT_TRUE(all_armed());
}

TEST_F(CanSimTest, AfterMaxRearmsInTheWindowTheNextFaultLatchesUntilAnOperatorArms) {
  configure("{max_rearms: 2, rearm_window_s: 60}");
  arm();
  for (int i = 0; i < 5; ++i) tick();
  for (int fault = 0; fault < 2; ++fault) {
    backend_->boards().inject(Fault{FaultKind::kSilence, 0, 5});
    for (int i = 0; i < 30; ++i) tick();
    ASSERT_EQ(backend_->mode(), HostMode::kArmed) << "automatic re-arm " << fault + 1;
  }
  events();
  backend_->boards().inject(Fault{FaultKind::kSilence, 0, 5});
  int safe_after = -1;
  for (int t = 1; t <= 500; ++t) {
    tick();
    if (safe_after < 0 && all_safe()) safe_after = t;
  }
  EXPECT_EQ(safe_after, 2) << "the third fault stops the robot as the others did";
  EXPECT_EQ(backend_->mode(), HostMode::kLatched) << "500 clean ticks later";
  EXPECT_EQ(backend_->drives(), hal::Drives::kLatched);
  EXPECT_TRUE(all_safe());
  const socketcan::HostCounters counters = backend_->counters();
  EXPECT_EQ(counters.safe_entries, 3u);
  EXPECT_EQ(counters.recoveries, 2u);
  EXPECT_EQ(counters.latches, 1u);
  std::vector<HostEvent::Kind> kinds;
  for (const HostEvent& e : events()) kinds.push_back(e.kind);
  EXPECT_EQ(kinds,
            (std::vector<HostEvent::Kind>{HostEvent::Kind::kSafeState, HostEvent::Kind::kLatched}));
  backend_->request_disarm();
  tick();
  EXPECT_EQ(backend_->drives(), hal::Drives::kLatched) << "a disarm keeps the latch";
  backend_->request_arm();  // the operator, from the loop thread
  EXPECT_EQ(backend_->drives(), hal::Drives::kArming);
  for (int i = 0; i < 10; ++i) tick();
  EXPECT_EQ(backend_->drives(), hal::Drives::kArmed);
  EXPECT_TRUE(all_armed());
}

TEST_F(CanSimTest, ASilentBoardDoesNotReadArmed) {
  configure("{stale_limit_ticks: 3}");
  arm();
  for (int i = 0; i < 5; ++i) tick();
  backend_->boards().inject(Fault{FaultKind::kSilence, 2, 2});
  tick();
  backend_->read(frame_->frame);
  EXPECT_FALSE(frame_->boards[2].armed) << "no status this exchange: no news of arming";
  EXPECT_FALSE(frame_->boards[2].online);
  EXPECT_TRUE(frame_->boards[1].armed);
}

TEST_F(CanSimTest, AFaultWhileArmingIsCounted) {
  backend_->boards().inject(Fault{FaultKind::kSilence, 4, 1000});
  std::string why;
  EXPECT_FALSE(jointd::hal::arm_now(*backend_, why));
  EXPECT_GT(backend_->counters().arming_faults, 0u);
  EXPECT_EQ(backend_->counters().safe_entries, 0u);
}

TEST_F(CanSimTest, ArmingFailsNamingASilentBoard) {
  backend_->boards().inject(Fault{FaultKind::kSilence, 4, 1000});
  std::string why;
  EXPECT_FALSE(jointd::hal::arm_now(*backend_, why));
  EXPECT_NE(why.find("board 4: no status reply"), std::string::npos) << why;
  EXPECT_EQ(backend_->mode(), HostMode::kDisarmed);
}

TEST_F(CanSimTest, TheInterfaceCountsAsDownUntilABoardAnswers) {
  arm();
  for (int i = 0; i < 5; ++i) tick();
  backend_->boards().inject(Fault{FaultKind::kLinkDown, 0, 3});
  for (std::uint8_t b = 0; b < 6; ++b) backend_->boards().inject(Fault{FaultKind::kSilence, b, 8});
  for (int i = 0; i < 6; ++i) tick();  // the link is up again, the sends go out, nobody answers
  backend_->read(frame_->frame);
  EXPECT_TRUE(frame_->boards[0].fault_bits & socketcan::kHostNetworkDown)
      << "a frame sent is no evidence the bus works";
  for (int i = 0; i < 30; ++i) tick();
  EXPECT_EQ(backend_->mode(), HostMode::kArmed);
}

struct ReadingCase {
  const char* name;
  const char* joint;
  FaultKind kind;
  double position;  // kWrongReading
  std::uint64_t socketcan::HostCounters::*counter;
};

class CanSimReadingTest : public CanSimTest, public ::testing::WithParamInterface<ReadingCase> {};

TEST_P(CanSimReadingTest, ARefusedReadingMakesThatJointInvalidAndUndrivenWhileTheRestRunOn) {
  const ReadingCase& c = GetParam();
  arm();
  const std::size_t joint = can_test::joint_index(*backend_, c.joint);
  const hal::JointInfo& info = backend_->joints()[joint];
  for (std::size_t j = 0; j < commands_.size(); ++j)
    if (backend_->joints()[j].board == info.board) commands_[j] = 3.0;
  for (int i = 0; i < 20; ++i) tick();
  events();
  const std::size_t neighbour = joint + (info.channel == 0 ? 1 : -1);
  // 20 ticks: the step limit widens with the time since the last good reading (0.08 rad a tick at
  // 20 rad/s), so a wrong reading held long enough becomes a plausible motion.
  backend_->boards().inject(Fault{c.kind, info.board, 20, 1, 0, info.channel, c.position});
  for (int t = 1; t <= 20; ++t) {
    tick();
    backend_->read(frame_->frame);
    ASSERT_FALSE(frame_->joints[joint].valid) << c.name << " tick " << t;
    ASSERT_TRUE(frame_->joints[neighbour].valid) << c.name << ": the board's other joints run on";
    ASSERT_TRUE(std::isfinite(frame_->joints[joint].position));
    ASSERT_TRUE(std::isfinite(frame_->joints[joint].velocity));
  }
  EXPECT_EQ(backend_->mode(), HostMode::kArmed);
  EXPECT_TRUE(all_armed());
  // Not driven: its motor coasts to a stop while its neighbour is still driven at 3 V.
  EXPECT_LT(std::fabs(backend_->boards().plant().joints[joint].velocity),
            0.05 * std::fabs(backend_->boards().plant().joints[neighbour].velocity))
      << c.name;
  EXPECT_EQ(backend_->counters().*c.counter, 20u) << c.name;
  for (int i = 0; i < 3; ++i) tick();
  backend_->read(frame_->frame);
  EXPECT_TRUE(frame_->joints[joint].valid) << c.name << ": valid again once it reads plausibly";
  std::vector<HostEvent> invalid, valid;
  for (const HostEvent& e : events()) {
    if (e.kind == HostEvent::Kind::kJointInvalid) invalid.push_back(e);
    if (e.kind == HostEvent::Kind::kJointValid) valid.push_back(e);
  }
  ASSERT_EQ(invalid.size(), 1u) << c.name << ": logged once per onset";
  EXPECT_EQ(invalid[0].joint, static_cast<int>(joint));
  EXPECT_EQ(invalid[0].board, info.board);
  EXPECT_EQ(invalid[0].channel, info.channel);
  const std::string line = socketcan::describe(invalid[0], backend_->joints());
  EXPECT_NE(line.find(std::string(c.joint) + " (board " + std::to_string(info.board) + " channel " +
                      std::to_string(info.channel) + ") invalid"),
            std::string::npos)
      << line;
  EXPECT_EQ(valid.size(), 1u) << c.name;
}

INSTANTIATE_TEST_SUITE_P(
    Readings, CanSimReadingTest,
    ::testing::Values(ReadingCase{"no_reading", "l_knee_pitch", FaultKind::kNoReading, 0,
                                  &socketcan::HostCounters::missing_readings},
                      // The vcan guest's random frame: an ankle at -2.20 rad, range [-0.8, 0.9].
                      ReadingCase{"out_of_range", "l_ankle_pitch", FaultKind::kWrongReading, -2.2,
                                  &socketcan::HostCounters::out_of_range_readings},
                      // In range, but 1.9 rad from where the knee was a period ago.
                      ReadingCase{"implausible_step", "l_knee_pitch", FaultKind::kWrongReading,
                                  2.15, &socketcan::HostCounters::implausible_steps}),
    [](const ::testing::TestParamInfo<ReadingCase>& info) { return std::string(info.param.name); });

TEST_F(CanSimTest, ADuplicatedStatusIsCountedAndIgnored) {
  arm();
  commands_[knee_] = 6.0;
  for (int i = 0; i < 20; ++i) tick();
  backend_->boards().inject(Fault{FaultKind::kDuplicateStatus, 1, 10});
  for (int i = 0; i < 10; ++i) {
    tick();
    backend_->read(frame_->frame);
    ASSERT_TRUE(std::isfinite(frame_->joints[knee_].velocity)) << "tick " << i;
    ASSERT_TRUE(frame_->joints[knee_].valid);
  }
  EXPECT_NEAR(frame_->joints[knee_].velocity, backend_->boards().plant().joints[knee_].velocity,
              0.05 * std::fabs(backend_->boards().plant().joints[knee_].velocity));
  EXPECT_EQ(backend_->counters().duplicate_replies, 10u);
  EXPECT_EQ(backend_->counters().safe_entries, 0u);
  EXPECT_EQ(backend_->mode(), HostMode::kArmed);
}

TEST_F(CanSimTest, AStatusBeforeItsCommandIsNoReply) {
  arm();
  commands_[knee_] = 6.0;
  for (int i = 0; i < 20; ++i) tick();
  backend_->boards().inject(Fault{FaultKind::kEarlyStatus, 1, 10});
  for (int i = 0; i < 10; ++i) {
    tick();
    backend_->read(frame_->frame);
    ASSERT_TRUE(std::isfinite(frame_->joints[knee_].velocity)) << "tick " << i;
  }
  tick();  // the last one, sent after the tenth exchange, is drained by the next
  EXPECT_EQ(backend_->counters().late_replies, 10u) << "each early status discarded";
  EXPECT_EQ(backend_->counters().duplicate_replies, 0u) << "the real reply is the first one";
  EXPECT_EQ(backend_->mode(), HostMode::kArmed);
}

TEST_F(CanSimTest, TheCountersAreReadByTheirDeclaredNames) {
  arm();
  backend_->boards().inject(Fault{FaultKind::kDuplicateStatus, 1, 3});
  for (int i = 0; i < 5; ++i) tick();
  std::vector<hal::CounterReading> readings(64);
  readings.resize(backend_->read_counters(readings));
  ASSERT_EQ(readings.size(), settings::field_count<socketcan::HostCounters>());
  const socketcan::HostCounters counters = backend_->counters();
  std::size_t i = 0;
  settings::for_each_field<socketcan::HostCounters>([&](const auto& field) {
    EXPECT_EQ(readings[i].key, field.key);
    EXPECT_EQ(readings[i].doc, field.doc);
    EXPECT_EQ(readings[i].value, counters.*field.member) << field.key;
    ++i;
  });
  EXPECT_EQ(readings[0].key, "exchanges");
  EXPECT_GT(readings[0].value, 5u);
}

// Counts the bits of every frame either side puts on the in-process bus.
class CountingLink final : public socketcan::Transport {
 public:
  explicit CountingLink(BoardSimulator& boards) : link_(boards) {}
  socketcan::SendResult send(const can_frame& frame) noexcept override {
    bits_ += can::worst_case_frame_bits(frame.len);
    return link_.send(frame);
  }
  socketcan::ReceiveResult receive(can_frame& frame) noexcept override {
    const socketcan::ReceiveResult got = link_.receive(frame);
    if (got == socketcan::ReceiveResult::kFrame) bits_ += can::worst_case_frame_bits(frame.len);
    return got;
  }
  bool wait(const timespec& deadline) noexcept override { return link_.wait(deadline); }
  double bits() const { return bits_; }

 private:
  InProcessLink link_;
  double bits_ = 0;
};

TEST(CanSimBusLoad, TrafficSentOverTenSecondsTakesAtMostHalfTheBus) {
  const YAML::Node node = can_test::guroo_hal("can_sim", "{can_sim: {inner: mock}}");
  const settings::ConfigSource source{node, can_test::kGurooFile};
  const hal::HalConfig hal = hal::parse_hal_config(source);
  auto plant = hal::make_mock_backend();
  plant->configure(source);
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*plant, why));
  BoardSimulator boards(hal, parse_board_settings(source), *plant);
  CountingLink link(boards);
  socketcan::CanHost host(hal, socketcan::parse_host_settings(source, false), link);
  host.request_arm();
  while (host.drives() == hal::Drives::kArming) host.write(hal::CommandFrame{});
  ASSERT_EQ(host.drives(), hal::Drives::kArmed) << host.why_arming_failed();
  const double before = link.bits();
  std::vector<double> commands(hal.joints.size(), 1.0);
  const int ticks = 2500;
  for (int i = 0; i < ticks; ++i) {
    host.write(hal::CommandFrame{commands});
    boards.advance();
  }
  const double load = (link.bits() - before) / (ticks * hal.period_s) / can::kBitRate;
  std::printf("measured worst-case bus load, 10 s of GuRoo traffic: %.2f %%\n", 100 * load);
  EXPECT_LE(load, 0.50);
  EXPECT_EQ(host.counters().late_replies + host.counters().corrupt_frames, 0u);
}

}  // namespace
}  // namespace jointd::can_board_sim
