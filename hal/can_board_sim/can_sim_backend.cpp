#include <jointd/can_board_sim/can_sim_backend.hpp>
#include <jointd/settings/config_reader.hpp>
#include <jointd/socketcan/socketcan_backend.hpp>

#include <algorithm>
#include <string>

namespace jointd::can_board_sim {

socketcan::SendResult InProcessLink::send(const can_frame& frame) noexcept {
  if (boards_.link_down()) return socketcan::SendResult::kNetworkDown;  // ENETDOWN
  if (boards_.bus_off()) return socketcan::SendResult::kDropped;  // the controller holds nothing
  boards_.receive(frame);
  return socketcan::SendResult::kSent;
}

socketcan::ReceiveResult InProcessLink::receive(can_frame& frame) noexcept {
  return boards_.transmit(frame) ? socketcan::ReceiveResult::kFrame
                                 : socketcan::ReceiveResult::kEmpty;
}

namespace {

class CanSim final : public CanSimBackend {
 public:
  CanSim(const hal::Registry& plants, bool log_events) : plants_(plants), log_events_(log_events) {}

  void configure(const settings::ConfigSource& source) override {
    hal::HalConfig hal = hal::parse_hal_config(source);
    const socketcan::HostSettings host_settings = socketcan::parse_host_settings(source, false);
    socketcan::check_exchange_fits(source, host_settings, hal);
    const BoardSettings board_settings = parse_board_settings(source);
    std::unique_ptr<hal::Backend> plant;
    try {
      plant = plants_.create(board_settings.inner);
    } catch (const settings::ConfigError& e) {
      settings::ConfigReader(source)["can_sim"]["inner"].fail(e.what());
    }
    plant->configure(source);
    std::vector<FootSensorBoard> feet = foot_sensor_boards(source, host_settings, *plant);

    logger_.reset();
    host_.reset();
    link_.reset();
    boards_.reset();
    plant_ = std::move(plant);
    boards_ = std::make_unique<BoardSimulator>(hal, board_settings, *plant_, std::move(feet));
    link_ = std::make_unique<InProcessLink>(*boards_);
    host_ = std::make_unique<socketcan::CanHost>(hal, host_settings, *link_);
    if (log_events_) logger_ = std::make_unique<socketcan::EventLogger>(*host_);
    joints_ = std::move(hal.joints);
    board_count_ = hal.boards;
    period_ = hal.period_s;
  }

  std::span<const hal::JointInfo> joints() const override { return joints_; }
  std::size_t board_count() const override { return board_count_; }
  std::span<const hal::FootInfo> feet() const override {
    return host_ ? host_->feet() : std::span<const hal::FootInfo>{};
  }
  double period() const override { return period_; }

  void read(hal::StateFrame& out) noexcept override {
    host_->read(out);
    out.time = boards_->plant().time;
    out.base = boards_->plant().base;  // the IMU is not on the bus: the plant's own view
  }
  void write(const hal::CommandFrame& commands) noexcept override { host_->write(commands); }
  // The boards' drive power (the plant) first, then the boards over the bus; a disarm is the
  // boards', the power stays on.
  void request_arm() noexcept override {
    if (!host_) return;
    plant_->request_arm();
    if (plant_->drives() == hal::Drives::kArmed) host_->request_arm();
  }
  void request_disarm() noexcept override {
    if (host_) host_->request_disarm();
  }
  hal::Drives drives() const noexcept override {
    return host_ ? host_->drives() : hal::Drives::kDisarmed;
  }
  std::string arming_refusal() const override {
    if (!host_) return "can_sim backend not configured";
    if (plant_->drives() != hal::Drives::kArmed) return plant_->arming_refusal();
    return host_->why_arming_failed();
  }
  std::size_t read_counters(std::span<hal::CounterReading> out) const noexcept override {
    return host_ ? host_->read_counters(out) : 0;
  }
  void advance() noexcept override { boards_->advance(); }

  BoardSimulator& boards() override { return *boards_; }
  socketcan::HostMode mode() const override { return host_->mode(); }
  socketcan::HostCounters counters() const override { return host_->counters(); }
  std::size_t drain_events(
      const std::function<void(const socketcan::HostEvent&)>& consume) override {
    return logger_ ? 0 : host_->drain_events(consume);
  }

 private:
  const hal::Registry& plants_;
  bool log_events_;
  // Destroyed in reverse: logger, host, link, boards, then the plant they drive.
  std::unique_ptr<hal::Backend> plant_;
  std::unique_ptr<BoardSimulator> boards_;
  std::unique_ptr<InProcessLink> link_;
  std::unique_ptr<socketcan::CanHost> host_;
  std::unique_ptr<socketcan::EventLogger> logger_;
  std::vector<hal::JointInfo> joints_;
  std::size_t board_count_ = 0;
  double period_ = 0;
};

}  // namespace

std::unique_ptr<CanSimBackend> make_can_sim_backend(const hal::Registry& plants, bool log_events) {
  return std::make_unique<CanSim>(plants, log_events);
}

}  // namespace jointd::can_board_sim
