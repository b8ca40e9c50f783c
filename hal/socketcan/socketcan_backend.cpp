#include <jointd/hal/joint_map.hpp>
#include <jointd/socketcan/disarm.hpp>
#include <jointd/socketcan/socketcan_backend.hpp>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <system_error>

namespace jointd::socketcan {

EventLogger::EventLogger(CanHost& host)
    : host_(host), thread_([this](std::stop_token stop) {
        const auto log = [this](const HostEvent& event) {
          std::fprintf(stderr, "jointd socketcan: %s\n", describe(event, host_.joints()).c_str());
        };
        std::unique_lock lock(mutex_);
        while (!stop.stop_requested()) {
          wake_.wait_for(lock, stop, std::chrono::milliseconds(20), [] { return false; });
          host_.drain_events(log);
        }
        host_.drain_events(log);
      }) {}

EventLogger::~EventLogger() {
  thread_.request_stop();
  thread_.join();
}

namespace {

class SocketCan final : public SocketCanBackend {
 public:
  SocketCan(TransportFactory open_bus, bool log_events)
      : open_bus_(std::move(open_bus)), log_events_(log_events) {}

  void configure(const settings::ConfigSource& source) override {
    hal::HalConfig hal = hal::parse_hal_config(source);
    const HostSettings settings = parse_host_settings(source, true);
    check_exchange_fits(source, settings, hal);
    std::unique_ptr<Transport> bus;
    try {
      bus = open_bus_ ? open_bus_(hal, settings)
                      : open_can_socket(settings.interface,
                                        CanHost::receive_ids(hal.boards, settings.feet));
    } catch (const std::system_error& e) {
      const settings::ConfigReader interface =
          settings::ConfigReader(source)["socketcan"]["interface"];
      interface.fail(std::string("cannot open the CAN bus: ") + e.what());
    }
    logger_.reset();
    host_.reset();
    bus_ = std::move(bus);
    host_ = std::make_unique<CanHost>(hal, settings, *bus_);
    if (log_events_) logger_ = std::make_unique<EventLogger>(*host_);
    stop_frames_ = disarm_frames(hal);
    joints_ = std::move(hal.joints);
    boards_ = hal.boards;
    period_ = hal.period_s;
  }

  std::span<const hal::JointInfo> joints() const override { return joints_; }
  std::size_t board_count() const override { return boards_; }
  std::span<const hal::FootInfo> feet() const override {
    return host_ ? host_->feet() : std::span<const hal::FootInfo>{};
  }
  bool drives_hardware() const noexcept override { return true; }
  double period() const override { return period_; }

  void read(hal::StateFrame& out) noexcept override {
    host_->read(out);
    out.base = hal::BaseState{};  // no IMU on this bus
  }
  void write(const hal::CommandFrame& commands) noexcept override {
    if (!stopped_.load(std::memory_order_relaxed)) host_->write(commands);
  }
  void request_arm() noexcept override {
    if (host_) host_->request_arm();
  }
  void request_disarm() noexcept override {
    if (host_) host_->request_disarm();
  }
  hal::Drives drives() const noexcept override {
    return host_ ? host_->drives() : hal::Drives::kDisarmed;
  }
  std::string arming_refusal() const override {
    return host_ ? host_->why_arming_failed() : "socketcan backend not configured";
  }
  std::size_t read_counters(std::span<hal::CounterReading> out) const noexcept override {
    return host_ ? host_->read_counters(out) : 0;
  }
  // The disarm frames made at configure, on the open socket; the loop's write() sends nothing
  // after this (an exchange already under way may still finish: the boards' watchdogs cover it).
  void emergency_stop() noexcept override {
    stopped_.store(true, std::memory_order_relaxed);
    if (bus_) send_now(*bus_, stop_frames_);
  }

  HostMode mode() const override { return host_->mode(); }
  HostCounters counters() const override { return host_->counters(); }
  std::size_t drain_events(const std::function<void(const HostEvent&)>& consume) override {
    return logger_ ? 0 : host_->drain_events(consume);
  }

 private:
  TransportFactory open_bus_;
  bool log_events_;
  // Destroyed in reverse: the logger stops before the host it drains, the host before its bus.
  std::unique_ptr<Transport> bus_;
  std::unique_ptr<CanHost> host_;
  std::unique_ptr<EventLogger> logger_;
  std::vector<can_frame> stop_frames_;
  std::atomic<bool> stopped_{false};
  std::vector<hal::JointInfo> joints_;
  std::size_t boards_ = 0;
  double period_ = 0;
};

}  // namespace

std::unique_ptr<SocketCanBackend> make_socketcan_backend(TransportFactory open_bus,
                                                         bool log_events) {
  return std::make_unique<SocketCan>(std::move(open_bus), log_events);
}

}  // namespace jointd::socketcan
