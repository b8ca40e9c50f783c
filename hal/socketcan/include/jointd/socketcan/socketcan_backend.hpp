// The `socketcan` HAL backend: GuRoo's motor boards on a real CAN bus through a raw CAN socket
// (docs/can-protocol.md). Real-time clock: write() sends the tick's command frames and waits for
// the status replies until reply_timeout_s; read() gives the latest replies.
//
//   hal:
//     backend: socketcan
//     socketcan:
//       interface: can0           # the bus; set it up with `ip link set can0 type can
//                                 # bitrate 1000000 restart-ms 100` so bus-off restarts
//       bitrate: 1000000          # all optional from here; the deadline is the longer of
//       reply_timeout_s: 0.0015   # this and the exchange's worst-case bus time at bitrate
//       reply_margin_s: 0.0005    # plus this (docs/can-protocol.md, "Reply deadline")
//       stale_limit_ticks: 1      # missed deadlines in a row before a board counts as lost
//                                 # (and every joint goes safe); 2 rides through one lost
//                                 # reply at the cost of a tick more to react
//       velocity_filter: 0.5      # of the velocity estimated from successive positions
//       diagnostics_every_ticks: 4  # currents and fault bits, one board page at a time
//       resync_ticks: 3           # clean exchanges before a recovery re-arms
//       max_rearms: 3             # automatic re-arms after faults in rearm_window_s; the
//       rearm_window_s: 60        # next fault latches: disarmed until an operator arms
//       arm_timeout_s: 0.5
//       max_joint_speed_rad_s: 20   # a reading further from the last than this allows, or
//       position_tolerance_rad: 0.1 # beyond the range by more than this: that joint invalid
//
// The keys are declared once in host_settings.hpp; the safety state machine is host_safety.hpp's,
// fed by CanHost (can_host.hpp). What it decides is logged from a normal-priority thread
// ("every joint to the safe state: board 3: ...").
#pragma once

#include <jointd/hal/backend.hpp>
#include <jointd/socketcan/can_host.hpp>
#include <jointd/socketcan/transport.hpp>

#include <condition_variable>
#include <functional>
#include <memory>
#include <mutex>
#include <thread>

namespace jointd::socketcan {

// Writes the host's events to stderr (the journal, under systemd) from its own thread, so the RT
// path never formats or writes.
class EventLogger {
 public:
  explicit EventLogger(CanHost& host);
  ~EventLogger();
  EventLogger(const EventLogger&) = delete;
  EventLogger& operator=(const EventLogger&) = delete;

 private:
  CanHost& host_;
  std::mutex mutex_;
  std::condition_variable_any wake_;
  std::jthread thread_;
};

class SocketCanBackend : public hal::Backend {
 public:
  virtual HostMode mode() const = 0;
  virtual HostCounters counters() const = 0;
  // The safety events not yet logged; only without the logger (make_socketcan_backend's
  // `log_events` false), for tests.
  virtual std::size_t drain_events(const std::function<void(const HostEvent&)>& consume) = 0;
};

// Opens the bus for the host; by default the CAN socket on `interface`.
using TransportFactory =
    std::function<std::unique_ptr<Transport>(const hal::HalConfig&, const HostSettings&)>;

std::unique_ptr<SocketCanBackend> make_socketcan_backend(TransportFactory open_bus = {},
                                                         bool log_events = true);

}  // namespace jointd::socketcan
