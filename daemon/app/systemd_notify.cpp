#include "app/systemd_notify.hpp"

#include <systemd/sd-daemon.h>

#include <utility>

namespace jointd::app {

SystemdNotifier::SystemdNotifier() {
  std::uint64_t usec = 0;
  if (sd_watchdog_enabled(0, &usec) > 0) watchdog_interval_ = std::chrono::microseconds(usec);
}

void SystemdNotifier::ready(const std::string& status) const {
  sd_notifyf(0, "READY=1\nSTATUS=%s", status.c_str());
}

void SystemdNotifier::status(const std::string& status) const {
  sd_notifyf(0, "STATUS=%s", status.c_str());
}

void SystemdNotifier::stopping() {
  if (std::exchange(stopping_sent_, true)) return;
  sd_notify(0, "STOPPING=1");
}

WatchdogPinger::WatchdogPinger(std::chrono::microseconds interval,
                               std::function<std::uint64_t()> ticks)
    : interval_(interval),
      ticks_(std::move(ticks)),
      thread_([this](const std::stop_token& stop) { run(stop); }) {}

WatchdogPinger::~WatchdogPinger() {
  thread_.request_stop();
  thread_.join();
}

void WatchdogPinger::run(const std::stop_token& stop) {
  std::uint64_t pinged_at = ticks_();
  auto next = std::chrono::steady_clock::now();
  while (!stop.stop_requested()) {
    next += interval_ / 2;
    {
      std::unique_lock lock(mutex_);
      wake_.wait_until(lock, stop, next, [] { return false; });  // half an interval, or the stop
    }
    const std::uint64_t ticks = ticks_();
    if (stop.stop_requested() || ticks == pinged_at) continue;
    sd_notify(0, "WATCHDOG=1");
    pinged_at = ticks;
  }
}

}  // namespace jointd::app
