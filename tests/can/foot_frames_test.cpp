// The feet's load cells over the board protocol: simulated foot sensor boards answer each exchange
// with the Simbody GuRoo's cell forces, the host decodes them into the feet's state (to the
// frame's 0.2 N), and a foot whose frame does not come by the deadline reads invalid, counted,
// while the other foot and every joint run on.
#include <gtest/gtest.h>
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
  bool wait(const timespec&) noexcept override { return false; }
  canid_t drop_id = 0;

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

}  // namespace
}  // namespace jointd::can_board_sim
