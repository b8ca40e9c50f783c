// The `can_sim` HAL backend: the daemon's commands go through the board protocol — the very
// CanHost of the `socketcan` backend, the codec, simulated boards — to an inner plant backend, in
// lockstep and in-process (no sockets). So a simulated run exercises the real protocol, its
// scalings and its safety rules, and tests can inject bus and board faults deterministically.
//
//   hal:
//     backend: can_sim
//     ...                          # period_s, boards, joints: as for every backend
//     socketcan: {...}             # the host's settings (socketcan_backend.hpp), no interface
//     can_sim:
//       inner: sim                 # the plant: sim or mock, configured from its own section
//       watchdog_ticks: 2          # board firmware settings (board_simulator.hpp), optional
//       freeze_limit: 3
//     sim: {...}                   # the inner backend's section
//
// The CAN exchange itself delays each status by one period (a board answers tick N's command
// with the position it measured then; the daemon reads it at tick N + 1). With the `sim` plant,
// set its can.sensor_delay_ticks one lower than for a direct run to model the same robot.
#pragma once

#include <jointd/can_board_sim/board_simulator.hpp>
#include <jointd/socketcan/can_host.hpp>
#include <jointd/socketcan/transport.hpp>

#include <memory>

namespace jointd::can_board_sim {

// The host's side of an in-process bus to the boards: a command reaches them as it is sent, and
// their replies are there to receive at once.
class InProcessLink final : public socketcan::Transport {
 public:
  explicit InProcessLink(BoardSimulator& boards) : boards_(boards) {}
  socketcan::SendResult send(const can_frame& frame) noexcept override;
  socketcan::ReceiveResult receive(can_frame& frame) noexcept override;
  bool wait(const timespec&) noexcept override { return false; }

 private:
  BoardSimulator& boards_;
};

class CanSimBackend : public hal::Backend {
 public:
  virtual BoardSimulator& boards() = 0;
  virtual socketcan::HostMode mode() const = 0;
  virtual socketcan::HostCounters counters() const = 0;
  // Safety events not yet logged; only without the logger, for tests.
  virtual std::size_t drain_events(
      const std::function<void(const socketcan::HostEvent&)>& consume) = 0;
};

// `plants` creates the inner backend by name (the daemon passes its own registry).
std::unique_ptr<CanSimBackend> make_can_sim_backend(const hal::Registry& plants,
                                                    bool log_events = true);

}  // namespace jointd::can_board_sim
