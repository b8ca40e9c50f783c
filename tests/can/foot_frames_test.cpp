// The feet's load cells over the board protocol: simulated foot sensor boards answer each exchange
// with the Simbody GuRoo's cell forces, the host decodes them into the feet's state (to the
// frame's 0.2 N), and a foot whose frame does not come by the deadline, reports FAULT or has a cell
// without a reading reads invalid, counted, with its last good forces, while the other foot and
// every joint run on.
#include <gtest/gtest.h>
#include <jointd/can_board_sim/board_server.hpp>
#include <jointd/can_board_sim/can_sim_backend.hpp>
#include <jointd/sim/sim_backend.hpp>
#include <jointd/socketcan/can_host.hpp>

#include <string>
#include <vector>

#include "can_test_support.hpp"

namespace jointd::can_board_sim {
namespace {

// GuRoo's two feet as config/guroo.urdf has their spheres (the sim's cells), on boards 0 and 1.
const std::string kFeet =
    "{feet: [{name: l_foot, board: 0, cells: [[0.11, 0.04, -0.07], [0.11, -0.04, -0.07],"
    " [-0.05, 0.04, -0.07], [-0.05, -0.04, -0.07]]},"
    " {name: r_foot, board: 1, cells: [[0.11, 0.04, -0.07], [0.11, -0.04, -0.07],"
    " [-0.05, 0.04, -0.07], [-0.05, -0.04, -0.07]]}]}";

// The in-process bus with one foot sensor board's frames lost on their way to the host.
class LossyLink final : public socketcan::Transport {
 public:
  explicit LossyLink(BoardSimulator& boards) : link_(boards) {}
  socketcan::SendResult send(const can_frame& frame) noexcept override { return link_.send(frame); }
  socketcan::ReceiveResult receive(can_frame& frame) noexcept override {
    for (;;) {
      const socketcan::ReceiveResult got = link_.receive(frame);
      if (got == socketcan::ReceiveResult::kFrame && drop_id != 0 && frame.can_id == drop_id) {
        continue;
      }
      return got;
    }
  }
  // Every reply is in as soon as the commands are sent: a wait is the host waiting in vain.
  bool wait(const timespec&) noexcept override {
    ++waits;
    return false;
  }
  canid_t drop_id = 0;
  int waits = 0;

 private:
  InProcessLink link_;
};

struct Rig {
  Rig() {
    const YAML::Node node = can_test::guroo_hal("sim", "{socketcan: " + kFeet + "}");
    const settings::ConfigSource source{node, can_test::kGurooFile};
    plant->configure(source);
    const hal::HalConfig hal = hal::parse_hal_config(source);
    const socketcan::HostSettings settings = socketcan::parse_host_settings(source, false);
    boards = std::make_unique<BoardSimulator>(hal, BoardSettings{"sim"}, *plant,
                                              std::vector<FootSensorBoard>{{0, 0}, {1, 1}});
    link = std::make_unique<LossyLink>(*boards);
    host = std::make_unique<socketcan::CanHost>(hal, settings, *link);
    joints.resize(hal.joints.size());
    health.resize(hal.boards);
    feet.resize(host->feet().size());
    frame = hal::StateFrame{0, joints, health, {}, feet};
  }
  // One exchange (the host reads what its boards answered), then the plant's period.
  void tick() {
    host->write(hal::CommandFrame{});
    host->read(frame);
    boards->advance();
  }

  std::unique_ptr<sim::SimBackend> plant = sim::make_sim_backend();
  std::unique_ptr<BoardSimulator> boards;
  std::unique_ptr<LossyLink> link;
  std::unique_ptr<socketcan::CanHost> host;
  std::vector<hal::JointState> joints;
  std::vector<hal::BoardHealth> health;
  std::vector<hal::FootState> feet;
  hal::StateFrame frame;
};

TEST(CanFootFrames, TheHostReadsThePlantsCellsToTheFramesResolution) {
  Rig rig;
  ASSERT_EQ(rig.host->feet().size(), 2u);
  EXPECT_EQ(rig.host->feet()[1].name, "r_foot");
  EXPECT_DOUBLE_EQ(rig.host->feet()[0].cell_limit, 1638.0);
  double loaded = 0;
  for (int k = 0; k < 250; ++k) {  // 1 s of the disarmed robot settling onto its feet
    rig.host->write(hal::CommandFrame{});
    rig.host->read(rig.frame);
    // The boards answered with the plant's reading as of its last period.
    for (std::size_t f = 0; f < 2; ++f) {
      ASSERT_TRUE(rig.frame.feet[f].valid) << k;
      for (std::size_t c = 0; c < 4; ++c) {
        const double truth = rig.boards->plant().feet[f].force[c];
        ASSERT_NEAR(rig.frame.feet[f].force[c], std::min(truth, 1638.0), 0.1 + 1e-9) << k;
        loaded = std::max(loaded, truth);
      }
    }
    rig.boards->advance();
  }
  EXPECT_GT(loaded, 10.0) << "the feet did carry the robot";
  EXPECT_EQ(rig.host->counters().foot_frames_missed, 0u);
  EXPECT_EQ(rig.host->counters().late_replies, 0u);
}

TEST(CanFootFrames, AFootWhoseFrameMissesTheDeadlineIsInvalidAndCounted) {
  Rig rig;
  for (int k = 0; k < 10; ++k) rig.tick();
  rig.link->drop_id = can::message_id(can::MessageKind::kFootForces, 1, 0);
  for (int k = 0; k < 20; ++k) {
    rig.tick();
    EXPECT_TRUE(rig.frame.feet[0].valid) << k;
    EXPECT_FALSE(rig.frame.feet[1].valid) << k;
  }
  EXPECT_EQ(rig.host->counters().foot_frames_missed, 20u);
  rig.link->drop_id = 0;
  rig.tick();
  EXPECT_TRUE(rig.frame.feet[1].valid) << "valid again with its next frame";
  EXPECT_EQ(rig.host->counters().foot_frames_missed, 20u);
  // The joints never noticed: the feet are no board's.
  for (const hal::BoardHealth& board : rig.health) EXPECT_EQ(board.stale_ticks, 0u);
}

// The frames of one foot sensor board spoilt by a fault the boards' process takes on its control
// line: only that foot invalid, counted as a fault (its frames did come), its last good forces
// kept; valid again with the first clean frame.
void expect_only_the_foot_faulted(const std::string& line, std::size_t foot) {
  SCOPED_TRACE(line);
  Rig rig;
  for (int k = 0; k < 50; ++k) rig.tick();  // the robot settling onto its feet
  ASSERT_TRUE(rig.frame.feet[foot].valid);
  const hal::FootState last_good = rig.frame.feet[foot];
  const std::optional<Fault> fault = parse_fault(line);
  ASSERT_TRUE(fault);
  rig.boards->inject(*fault);
  for (int k = 0; k < 20; ++k) {
    rig.tick();
    ASSERT_FALSE(rig.frame.feet[foot].valid) << k;
    ASSERT_TRUE(rig.frame.feet[1 - foot].valid) << k;
    for (std::size_t c = 0; c < 4; ++c) {
      ASSERT_EQ(rig.frame.feet[foot].force[c], last_good.force[c]) << "cell " << c;
    }
  }
  EXPECT_EQ(rig.host->counters().foot_faults, 20u);
  EXPECT_EQ(rig.host->counters().foot_frames_missed, 0u);
  rig.tick();
  EXPECT_TRUE(rig.frame.feet[foot].valid) << "valid again with its first clean frame";
  EXPECT_EQ(rig.host->counters().foot_faults, 20u);
  for (const hal::JointState& joint : rig.joints) EXPECT_TRUE(joint.valid);
  for (const hal::BoardHealth& board : rig.health) EXPECT_EQ(board.stale_ticks, 0u);
}

TEST(CanFootFrames, ASensorBoardReportingFaultMakesOnlyItsFootInvalid) {
  expect_only_the_foot_faulted("foot_fault 1 20", 1);
}

TEST(CanFootFrames, ACellWithoutAReadingMakesItsFootInvalid) {
  // Cell 2 at 8191, the others read: the foot's centre of pressure needs every cell it has.
  expect_only_the_foot_faulted("foot_no_reading 0 20 2", 0);
}

TEST(CanFootFrames, ASilentSensorBoardIsMissedNotFaulted) {
  Rig rig;
  for (int k = 0; k < 10; ++k) rig.tick();
  rig.boards->inject(*parse_fault("foot_silence 0 5"));
  for (int k = 0; k < 5; ++k) {
    rig.tick();
    EXPECT_FALSE(rig.frame.feet[0].valid) << k;
    EXPECT_TRUE(rig.frame.feet[1].valid) << k;
  }
  rig.tick();
  EXPECT_TRUE(rig.frame.feet[0].valid);
  EXPECT_EQ(rig.host->counters().foot_frames_missed, 5u);
  EXPECT_EQ(rig.host->counters().foot_faults, 0u);
}

TEST(CanFootFrames, ASilentSensorBoardIsWaitedForOnlyUntilItsSilentLimit) {
  Rig rig;  // foot_silent_limit_ticks 3
  for (int k = 0; k < 10; ++k) rig.tick();
  EXPECT_EQ(rig.link->waits, 0) << "every reply in: no wait";
  rig.link->drop_id = can::message_id(can::MessageKind::kFootForces, 1, 0);
  std::vector<int> waits;
  for (int k = 0; k < 6; ++k) {
    rig.link->waits = 0;
    rig.tick();
    waits.push_back(rig.link->waits);
  }
  EXPECT_EQ(waits, (std::vector<int>{1, 1, 1, 0, 0, 0})) << "waited out 3 deadlines, then not";
  EXPECT_EQ(rig.host->counters().foot_frames_missed, 6u) << "its foot invalid all the same";
  rig.link->drop_id = 0;
  rig.tick();
  EXPECT_TRUE(rig.frame.feet[1].valid) << "its frame taken with the statuses";
  rig.link->drop_id = can::message_id(can::MessageKind::kFootForces, 1, 0);
  rig.link->waits = 0;
  rig.tick();
  EXPECT_EQ(rig.link->waits, 1) << "heard again, so waited for again";
}

TEST(CanFootFrames, FootFaultLines) {
  const std::optional<Fault> cell = parse_fault("foot_no_reading 1 250 3");
  ASSERT_TRUE(cell);
  EXPECT_EQ(cell->kind, FaultKind::kFootNoReading);
  EXPECT_EQ(cell->board, 1);
  EXPECT_EQ(cell->duration_ticks, 250u);
  EXPECT_EQ(cell->channel, 3);
  EXPECT_FALSE(parse_fault("foot_no_reading 1 250 4")) << "a frame has four cells";
  EXPECT_FALSE(parse_fault("foot_no_reading 1 250"));
  EXPECT_FALSE(parse_fault("foot_silence 1 250 3"));
  EXPECT_EQ(parse_fault("foot_silence 16 1"), std::nullopt) << "boards 0-15";
}

}  // namespace
}  // namespace jointd::can_board_sim
