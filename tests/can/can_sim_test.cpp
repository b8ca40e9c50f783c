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
    ASSERT_TRUE(backend_->arm(why)) << why;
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
  ASSERT_TRUE(reference->arm(why));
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
  int safe_after = -1;
  bool reported = false;
  for (int t = 1; t <= 60; ++t) {
    tick();
    backend_->read(frame_->frame);
    for (const hal::BoardHealth& board : frame_->boards)
      reported |= (board.fault_bits & c.why) != 0;
    if (safe_after < 0 && all_safe()) safe_after = t;
  }
  ASSERT_GT(safe_after, 0) << c.name << ": never safe";
  EXPECT_LE(safe_after, 2) << c.name;
  EXPECT_TRUE(reported) << c.name << ": health never named the cause";
  EXPECT_EQ(backend_->mode(), HostMode::kArmed) << c.name << ": not back after recovery";
  EXPECT_TRUE(all_armed()) << c.name;
  EXPECT_EQ(backend_->counters().recoveries, 1u);
  bool logged_safe = false, logged_recovery = false;
  for (const HostEvent& e : events()) {
    // The board's own bits come with its diagnostics, right after.
    logged_safe |=
        (e.kind == HostEvent::Kind::kSafeState || e.kind == HostEvent::Kind::kBoardFaults) &&
        (e.bits & c.why);
    logged_recovery |= e.kind == HostEvent::Kind::kRecovered && e.bits == 1;
  }
  EXPECT_TRUE(logged_safe) << c.name;
  EXPECT_TRUE(logged_recovery) << c.name;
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
        FaultCase{"bus_off", Fault{FaultKind::kBusOff, 0, 10}, socketcan::kHostBusOff}),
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

TEST_F(CanSimTest, WithoutAutoRearmTheRobotStaysDisarmedUntilArmed) {
  configure("{auto_rearm: false}");
  arm();
  for (int i = 0; i < 5; ++i) tick();
  backend_->boards().inject(Fault{FaultKind::kSilence, 0, 5});
  for (int i = 0; i < 30; ++i) tick();
  EXPECT_EQ(backend_->mode(), HostMode::kDisarmed);
  EXPECT_TRUE(all_safe());
  arm();
  tick();
  EXPECT_TRUE(all_armed());
}

TEST_F(CanSimTest, ArmingFailsNamingASilentBoard) {
  backend_->boards().inject(Fault{FaultKind::kSilence, 4, 1000});
  std::string why;
  EXPECT_FALSE(backend_->arm(why));
  EXPECT_NE(why.find("board 4: no status reply"), std::string::npos) << why;
  EXPECT_EQ(backend_->mode(), HostMode::kDisarmed);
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
  ASSERT_TRUE(plant->arm(why));
  BoardSimulator boards(hal, parse_board_settings(source), *plant);
  CountingLink link(boards);
  socketcan::CanHost host(hal, socketcan::parse_host_settings(source, false), link);
  ASSERT_TRUE(host.arm(why, true)) << why;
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
