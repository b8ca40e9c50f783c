// The systemd notify protocol (Type=notify): READY=1 once the loop runs, STATUS= lines,
// STOPPING=1, and WATCHDOG=1 only while the RT loop ticks. Without NOTIFY_SOCKET these do nothing.
//
// The watchdog's pings come from a thread that does nothing else — no disk I/O, no lock another
// thread holds for long — so a save stuck in fsync never silences them. Every half watchdog
// interval it pings if the loop's tick count has advanced since its previous ping, and stays
// silent otherwise: a loop that stops ticking gets the unit killed (and restarted) by systemd
// within 1.5 watchdog intervals of its last tick. A loop that ticks in its safe state (a bus-off,
// every board stale) is alive and handling the fault, so it keeps pinging.
#pragma once

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <functional>
#include <mutex>
#include <stop_token>
#include <string>
#include <thread>

namespace jointd::app {

class SystemdNotifier {
 public:
  SystemdNotifier();
  void ready(const std::string& status) const;
  void status(const std::string& status) const;
  // STOPPING=1, once; systemd's watchdog no longer applies from here (a last save may be slow).
  void stopping();
  bool watchdog_enabled() const noexcept { return watchdog_interval_.count() > 0; }
  std::chrono::microseconds watchdog_interval() const noexcept { return watchdog_interval_; }

 private:
  std::chrono::microseconds watchdog_interval_{0};
  bool stopping_sent_ = false;
};

class WatchdogPinger {
 public:
  // Pings every `interval` / 2 while `ticks()` (any thread, lock-free) advances.
  WatchdogPinger(std::chrono::microseconds interval, std::function<std::uint64_t()> ticks);
  ~WatchdogPinger();
  WatchdogPinger(const WatchdogPinger&) = delete;
  WatchdogPinger& operator=(const WatchdogPinger&) = delete;

 private:
  void run(const std::stop_token& stop);

  std::chrono::microseconds interval_;
  std::function<std::uint64_t()> ticks_;
  std::mutex mutex_;
  std::condition_variable_any wake_;
  std::jthread thread_;  // last: started once the members it uses exist
};

}  // namespace jointd::app
