// How the daemon side of the board protocol moves frames: a raw CAN socket on the robot, one end
// of an AF_UNIX SOCK_SEQPACKET socketpair carrying struct can_frame in host tests (this machine's
// kernel has no AF_CAN), or the in-process link of the lockstep simulation (hal/can_board_sim).
//
// [RT] send, receive and wait: noexcept, no allocation, never sleep past the given deadline.
#pragma once

#include <linux/can.h>
#include <time.h>

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <utility>

namespace jointd::socketcan {

enum class SendResult : std::uint8_t {
  kSent,
  kDropped,      // ENOBUFS or EAGAIN: the queue is full; the frame is gone, never retried
  kNetworkDown,  // ENETDOWN: the interface is down (or gone)
  kFailed,       // anything else
};

enum class ReceiveResult : std::uint8_t { kFrame, kEmpty, kNetworkDown, kFailed };

class Transport {
 public:
  virtual ~Transport() = default;

  virtual SendResult send(const can_frame& frame) noexcept = 0;
  virtual ReceiveResult receive(can_frame& frame) noexcept = 0;  // never blocks
  // Until a frame may be there to receive (true) or `deadline` on CLOCK_MONOTONIC has passed
  // (false). A lockstep link answers at once: whatever the far side sends has been sent.
  virtual bool wait(const timespec& deadline) noexcept = 0;
  // Frames the kernel dropped because the receive queue was full (SO_RXQ_OVFL), lifetime.
  virtual std::uint64_t receive_overflows() const noexcept { return 0; }
};

// Sends `frames` in order now, for a stop that must get out: a frame refused with a full queue
// (kDropped) is tried again after 1 ms, at most `attempts` times in all. The number sent. Async-
// signal-safe over a frame socket (send(2) and nanosleep(2) only): a fatal-signal handler calls it.
std::size_t send_now(Transport& bus, std::span<const can_frame> frames, int attempts = 5) noexcept;

// A non-blocking raw CAN socket on `interface` that receives exactly the standard identifiers
// `ids` (CAN_RAW_FILTER) and the error classes the host acts on (CAN_RAW_ERR_FILTER: bus-off,
// restart, controller and transceiver state, TX timeout; bus errors and missing ACKs flood and are
// left out), counting receive-queue drops (SO_RXQ_OVFL). Throws std::system_error naming the step.
std::unique_ptr<Transport> open_can_socket(const std::string& interface,
                                           std::span<const canid_t> ids);

// Takes ownership of one end of a frame socketpair; CAN socket options do not apply there.
std::unique_ptr<Transport> adopt_frame_socket(int fd);
// socketpair(AF_UNIX, SOCK_SEQPACKET) with both ends non-blocking. Throws std::system_error.
std::pair<int, int> make_frame_socketpair();

// CLOCK_MONOTONIC now, and `seconds` after `from`.
timespec monotonic_now() noexcept;
timespec after(const timespec& from, double seconds) noexcept;

}  // namespace jointd::socketcan
