// The systemd notify protocol (Type=notify): READY=1 once the loop runs, STATUS= lines, and
// WATCHDOG=1 only while the RT loop is making progress. Without NOTIFY_SOCKET these do nothing.
#pragma once

#include <chrono>
#include <string>

namespace jointd::app {

class SystemdNotifier {
 public:
  SystemdNotifier();
  void ready(const std::string& status) const;
  void status(const std::string& status) const;
  void stopping() const;
  // Sends WATCHDOG=1 when `healthy` and the watchdog interval's half has passed.
  void keep_alive(bool healthy);
  bool watchdog_enabled() const noexcept { return watchdog_interval_.count() > 0; }

 private:
  std::chrono::microseconds watchdog_interval_{0};
  std::chrono::steady_clock::time_point last_ping_{};
};

}  // namespace jointd::app
