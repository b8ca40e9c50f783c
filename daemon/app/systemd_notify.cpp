#include "app/systemd_notify.hpp"

#include <systemd/sd-daemon.h>

#include <cstdint>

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

void SystemdNotifier::stopping() const {
  sd_notify(0, "STOPPING=1");
}

void SystemdNotifier::keep_alive(bool healthy) {
  if (!watchdog_enabled() || !healthy) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_ping_ < watchdog_interval_ / 2) return;
  sd_notify(0, "WATCHDOG=1");
  last_ping_ = now;
}

}  // namespace jointd::app
