// Hostile bus traffic against both ends of the protocol: the fuzz frames reach the simulated
// boards (the firmware) and the daemon's CanHost, exchange after exchange. Nothing may crash, and
// the host, never armed, must never arm itself from what it hears.
#include <yaml-cpp/yaml.h>
#include <jointd/can_board_sim/board_simulator.hpp>
#include <jointd/hal/joint_map.hpp>
#include <jointd/hal/mock_backend.hpp>
#include <jointd/socketcan/can_host.hpp>

#include <cstdlib>
#include <memory>
#include <span>
#include <vector>

#include "fuzz_frames.hpp"

namespace {

using namespace jointd;

// Replays fuzz frames to the host, a few per exchange.
class FuzzBus final : public socketcan::Transport {
 public:
  socketcan::SendResult send(const can_frame&) noexcept override {
    return socketcan::SendResult::kSent;
  }
  socketcan::ReceiveResult receive(can_frame& frame) noexcept override {
    if (next_ >= frames_.size() || budget_ == 0) return socketcan::ReceiveResult::kEmpty;
    --budget_;
    frame = frames_[next_++];
    return socketcan::ReceiveResult::kFrame;
  }
  bool wait(const timespec&) noexcept override { return false; }
  std::vector<can_frame> frames_;
  std::size_t next_ = 0;
  std::size_t budget_ = 0;
};

const char* const kRobot = R"(
backend: can_sim
period_s: 0.004
boards: 3
joints:
  - {name: hip, board: 0, channel: 0, actuator: dc_motor, command_limit: 24, range: [-1, 1]}
  - {name: knee, board: 0, channel: 2, actuator: dc_motor, command_limit: 24, range: [0, 2]}
  - {name: ankle, board: 1, channel: 1, actuator: dc_motor, command_limit: 24, range: [-1, 1]}
  - {name: elbow, board: 2, channel: 4, actuator: servo, command_limit: 2, range: [0, 2]}
can_sim: {inner: mock}
)";

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const YAML::Node node = YAML::Load(kRobot);
  const settings::ConfigSource source{node, "fuzz.yaml"};
  static const hal::HalConfig hal = hal::parse_hal_config(source);

  auto plant = hal::make_mock_backend();
  plant->configure(source);
  std::string why;
  if (!jointd::hal::arm_now(*plant, why)) std::abort();
  can_board_sim::BoardSimulator boards(hal, can_board_sim::parse_board_settings(source), *plant);
  FuzzBus bus;
  for (std::size_t at = 0; at + fuzz::kFrameBytes <= size; at += fuzz::kFrameBytes) {
    bus.frames_.push_back(fuzz::frame_at(data + at));
  }
  socketcan::CanHost host(hal, socketcan::HostSettings{}, bus);

  std::vector<hal::JointState> joints(hal.joints.size());
  std::vector<hal::BoardHealth> health(hal.boards);
  hal::StateFrame frame{0, joints, health, {}, {}};
  const std::vector<double> commands = {1.0, -30.0, 5.0, 1.5};
  can_frame reply{};
  while (bus.next_ < bus.frames_.size()) {
    const std::size_t first = bus.next_;
    bus.budget_ = 1 + (bus.frames_[first].data[7] & 7);
    for (std::size_t i = first; i < std::min(bus.frames_.size(), first + bus.budget_); ++i) {
      boards.receive(bus.frames_[i]);
    }
    while (boards.transmit(reply)) {
    }
    host.write(hal::CommandFrame{commands});
    host.read(frame);
    boards.advance();
    if (host.mode() == socketcan::HostMode::kArmed) std::abort();
  }
  return 0;
}
