// Simulated boards on a real bus (a CAN interface) or a frame socketpair, in real time: each frame
// is handled as it arrives and the replies go out at once. The plant steps one period per host
// exchange (the first command of a new sequence number ends the previous period), and once per
// `idle_period_s` while no exchange comes, so the board watchdogs see time pass when the host
// falls silent. Faults are injected by lines on a control descriptor (parse_fault).
#pragma once

#include <jointd/can_board_sim/board_simulator.hpp>
#include <jointd/socketcan/transport.hpp>

#include <atomic>
#include <optional>
#include <string>
#include <string_view>

namespace jointd::can_board_sim {

// One control line: "<kind> <board> <ticks> [<delay ticks> | <fault bits>]" with kind one of
// silence, late, corrupt, frozen, latch, duplicate, early; "no_reading <board> <ticks> <channel>",
// "reading <board> <ticks> <channel> <rad>"; or "bus_off <ticks>", "bus_off_quiet <ticks>" (no
// restart frame at the end, as `ip link set down/up`), "error_passive <ticks>"; for a foot sensor
// board (its own number) "foot_silence <board> <ticks>", "foot_fault <board> <ticks>",
// "foot_no_reading <board> <ticks> <cell>".
std::optional<Fault> parse_fault(std::string_view line);

class BoardServer {
 public:
  BoardServer(BoardSimulator& boards, socketcan::Transport& bus, double idle_period_s);

  // Until `stop` is set, or the control descriptor (when >= 0) says "quit" or reaches its end.
  // Unparsable control lines are reported on stderr and ignored.
  void run(const std::atomic<bool>& stop, int control_fd = -1);

 private:
  void flush() noexcept;
  bool read_control(int fd);  // false: stop

  BoardSimulator& boards_;
  socketcan::Transport& bus_;
  double idle_period_s_;
  bool has_sequence_ = false;
  std::uint8_t sequence_ = 0;
  std::string control_;
};

}  // namespace jointd::can_board_sim
