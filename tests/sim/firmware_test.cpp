// The board firmware and CAN model alone: encoder counts, the velocity estimate, the current
// reading, lost frames, staleness.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "board_firmware.hpp"

namespace jointd::sim {
namespace {

const std::vector<hal::JointInfo> kJoints{
    {"knee", hal::ActuatorKind::kDcMotor, 0, 0, 24.0, -3.0, 3.0},
    {"elbow", hal::ActuatorKind::kServo, 1, 0, 2.0, 0.0, 2.0},
};

CanParameters can_with(double loss, int stale_limit) {
  CanParameters can;
  can.frame_loss_probability = loss;
  can.stale_limit_ticks = stale_limit;
  return can;
}

struct Bench {
  explicit Bench(double loss = 0, int stale_limit = 5) : can(can_with(loss, stale_limit)) {
    firmware.start(std::vector<double>{0.0, 0.5}, std::vector<double>{0.0, 0.0});
  }
  hal::StateFrame read() {
    firmware.read(frame);
    return frame;
  }
  SensorParameters sensors{500, 0.5, 0.01, 0.005};
  CanParameters can;
  BoardFirmware firmware{kJoints, 2, sensors, can, 156, 0.004, 3};
  std::vector<hal::JointState> joints = std::vector<hal::JointState>(2);
  std::vector<hal::BoardHealth> boards = std::vector<hal::BoardHealth>(2);
  hal::StateFrame frame{0, joints, boards, {}, {}};
};

const double kCount = 2 * std::numbers::pi / (500 * 4 * 156);  // rad per encoder count

TEST(BoardFirmware, EncoderCountsThroughTheGearheadAndServoPotentiometer) {
  Bench bench;
  bench.firmware.sample(std::vector<double>{10.4 * kCount, 0.5137},
                        std::vector<double>{1.234, 0.0});
  const hal::StateFrame frame = bench.read();
  EXPECT_DOUBLE_EQ(frame.joints[0].position, 10 * kCount);
  EXPECT_DOUBLE_EQ(frame.joints[1].position, 102 * 0.005);
  EXPECT_DOUBLE_EQ(frame.joints[0].current, 1.23);
  EXPECT_TRUE(frame.joints[0].valid);
}

TEST(BoardFirmware, VelocityIsTheFilteredCountDifference) {
  Bench bench;
  // 100 counts per period: 100 * kCount / 0.004 s; the filter takes half of each new difference.
  const double speed = 100 * kCount / 0.004;
  bench.firmware.sample(std::vector<double>{100.5 * kCount, 0.5}, std::vector<double>{0, 0});
  EXPECT_NEAR(bench.read().joints[0].velocity, 0.5 * speed, 1e-12);
  bench.firmware.sample(std::vector<double>{200.5 * kCount, 0.5}, std::vector<double>{0, 0});
  EXPECT_NEAR(bench.read().joints[0].velocity, 0.75 * speed, 1e-12);
}

TEST(BoardFirmware, CommandsActOnlyWhenArmedAndAreClamped) {
  Bench bench;
  bench.firmware.write(std::vector<double>{12.0, 1.5});
  bench.firmware.transmit();
  EXPECT_EQ(bench.firmware.applied(0), 0.0);  // not armed: nothing was sent
  bench.firmware.arm();
  EXPECT_EQ(bench.firmware.applied(1), 100 * 0.005);  // a servo holds its measured position
  bench.firmware.write(std::vector<double>{99.0, 7.0});
  bench.firmware.transmit();
  EXPECT_EQ(bench.firmware.applied(0), 24.0);
  EXPECT_EQ(bench.firmware.applied(1), 2.0);
}

TEST(BoardFirmware, ABoardHoldsItsLastCommandWhenFramesAreLost) {
  Bench bench(1.0, 3);  // every frame lost
  bench.firmware.arm();
  bench.firmware.write(std::vector<double>{12.0, 1.5});
  bench.firmware.transmit();
  EXPECT_EQ(bench.firmware.applied(0), 0.0);
  for (int k = 1; k <= 4; ++k) {
    bench.firmware.sample(std::vector<double>{0.3, 1.0}, std::vector<double>{0, 0});
    const hal::StateFrame frame = bench.read();
    EXPECT_EQ(frame.boards[0].stale_ticks, static_cast<std::uint64_t>(k));
    EXPECT_EQ(frame.joints[0].position, 0.0);  // the last reading that arrived
    EXPECT_EQ(frame.joints[0].valid, k <= 3) << "period " << k;
  }
  EXPECT_EQ(bench.read().boards[0].frames_lost, 5u);  // one command frame, four status frames
}

TEST(BoardFirmware, LossIsDrawnFromTheSeed) {
  Bench a(0.5), b(0.5);
  for (int k = 0; k < 200; ++k) {
    a.firmware.sample(std::vector<double>{0, 0}, std::vector<double>{0, 0});
    b.firmware.sample(std::vector<double>{0, 0}, std::vector<double>{0, 0});
  }
  const auto lost = a.read().boards[0].frames_lost;
  EXPECT_EQ(lost, b.read().boards[0].frames_lost);
  EXPECT_GT(lost, 60u);  // about 100 of 200
  EXPECT_LT(lost, 140u);
}

}  // namespace
}  // namespace jointd::sim
