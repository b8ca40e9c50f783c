// The frames that stop every drive (socketcan/disarm.hpp): what the socketcan backend's
// emergency_stop and jointd-disarm send, that they disarm every simulated board, and send_now's
// bounded retry of a full queue.
#include <gtest/gtest.h>
#include <jointd/can_board_sim/board_simulator.hpp>
#include <jointd/hal/mock_backend.hpp>
#include <jointd/socketcan/disarm.hpp>
#include <jointd/socketcan/socketcan_backend.hpp>

#include <cstring>
#include <memory>
#include <vector>

#include "can_test_support.hpp"

namespace jointd::socketcan {
namespace {

using can_test::guroo_hal;

// Every frame sent, and the results to give: kSent once `results` is used up.
class RecordingBus final : public Transport {
 public:
  explicit RecordingBus(std::vector<SendResult> results = {}) : results_(std::move(results)) {}
  SendResult send(const can_frame& frame) noexcept override {
    ++attempts;
    const SendResult result = next_ < results_.size() ? results_[next_++] : SendResult::kSent;
    if (result == SendResult::kSent) sent.push_back(frame);
    return result;
  }
  ReceiveResult receive(can_frame&) noexcept override { return ReceiveResult::kEmpty; }
  bool wait(const timespec&) noexcept override { return false; }

  std::vector<can_frame> sent;
  int attempts = 0;

 private:
  std::vector<SendResult> results_;
  std::size_t next_ = 0;
};

bool same(const can_frame& a, const can_frame& b) {
  return a.can_id == b.can_id && a.len == b.len && std::memcmp(a.data, b.data, a.len) == 0;
}

class DisarmTest : public ::testing::Test {
 protected:
  YAML::Node node_ = guroo_hal("socketcan",
                               "{socketcan: {interface: recording}, "
                               "can_sim: {inner: mock}}");
  settings::ConfigSource source_{node_, can_test::kGurooFile};
  hal::HalConfig hal_ = hal::parse_hal_config(source_);
};

TEST_F(DisarmTest, OneDisarmedSentinelCommandPerBoardPage) {
  const std::vector<can_frame> frames = disarm_frames(hal_, 7);
  ASSERT_EQ(frames.size(), 7u) << "five DC boards, the servo board's two pages";
  std::vector<std::pair<int, int>> pages;
  for (const can_frame& frame : frames) {
    can::Address at;
    can::Command command;
    ASSERT_TRUE(can::decode_command(frame, at, command));
    pages.emplace_back(at.board, at.page);
    EXPECT_EQ(command.flags & can::kCommandArm, 0);
    EXPECT_EQ(command.sequence, 7);
    for (const std::int16_t raw : command.raw) EXPECT_EQ(raw, can::kCommandSentinel);
  }
  const std::vector<std::pair<int, int>> expected{{0, 0}, {1, 0}, {2, 0}, {3, 0},
                                                  {4, 0}, {5, 0}, {5, 1}};
  EXPECT_EQ(pages, expected);
}

TEST_F(DisarmTest, TheFramesDisarmEveryArmedBoard) {
  const std::unique_ptr<hal::Backend> plant = hal::make_mock_backend();
  plant->configure(source_);
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*plant, why)) << why;
  can_board_sim::BoardSimulator boards(hal_, can_board_sim::parse_board_settings(source_), *plant);
  for (const can_frame& frame : disarm_frames(hal_, 1)) {
    can_frame armed = frame;
    armed.data[7] |= can::kCommandArm;
    armed.data[0] = 0x10;  // a few volts on channel 0
    armed.data[1] = 0x27;
    boards.receive(armed);
  }
  for (std::size_t b = 0; b < boards.board_count(); ++b) ASSERT_TRUE(boards.board(b).armed) << b;
  for (const can_frame& frame : disarm_frames(hal_, 2)) boards.receive(frame);
  for (std::size_t b = 0; b < boards.board_count(); ++b) {
    EXPECT_FALSE(boards.board(b).armed) << "board " << b;
    EXPECT_EQ(boards.board(b).latched, 0) << "a disarm, not a fault";
  }
}

TEST_F(DisarmTest, EmergencyStopSendsThemOnTheOpenBusAndTheLoopSendsNoMore) {
  RecordingBus* bus = nullptr;
  auto backend = make_socketcan_backend(
      [&bus](const hal::HalConfig&, const HostSettings&) {
        auto recording = std::make_unique<RecordingBus>();
        bus = recording.get();
        return recording;
      },
      false);
  backend->configure(source_);
  ASSERT_NE(bus, nullptr);
  std::vector<double> commands(backend->joints().size(), 5.0);
  backend->write(hal::CommandFrame{commands});
  const std::size_t before = bus->sent.size();
  ASSERT_EQ(before, 7u) << "one exchange's command frames";

  backend->emergency_stop();
  const std::vector<can_frame> expected = disarm_frames(hal_);
  ASSERT_EQ(bus->sent.size(), before + expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_TRUE(same(bus->sent[before + i], expected[i])) << "frame " << i;
  }
  backend->write(hal::CommandFrame{commands});
  EXPECT_EQ(bus->sent.size(), before + expected.size()) << "no command after the stop";
}

TEST(SendNow, RetriesAFullQueueABoundedNumberOfTimes) {
  const std::vector<can_frame> frames(2, can_frame{});
  RecordingBus busy({SendResult::kDropped, SendResult::kDropped});
  EXPECT_EQ(send_now(busy, frames), 2u);
  EXPECT_EQ(busy.attempts, 4) << "the first frame went out on its third try";

  RecordingBus full(std::vector<SendResult>(10, SendResult::kDropped));
  EXPECT_EQ(send_now(full, frames, 5), 0u);
  EXPECT_EQ(full.attempts, 10) << "five tries a frame, then on";

  RecordingBus down({SendResult::kNetworkDown});
  EXPECT_EQ(send_now(down, frames), 1u);
  EXPECT_EQ(down.attempts, 2) << "a bus that is down is not waited for";
}

}  // namespace
}  // namespace jointd::socketcan
