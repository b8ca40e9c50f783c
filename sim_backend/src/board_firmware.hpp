// What the motor boards and the CAN bus do between the daemon and the plant, as the GuRoo firmware
// would: quantised encoder counts (quadrature, through the gearhead), optionally with seeded
// Gaussian noise on the position reported (not on the counts: the velocity estimate is the board's
// own), a velocity estimate from the count difference over one period smoothed by a first-order
// filter, a quantised current reading;
// command frames that take effect command_latency_ticks late, status frames that arrive
// sensor_delay_ticks late, and frames of either direction lost with a seeded probability (a board
// then holds its last command; the daemon keeps its last reading and the board turns stale).
//
// Not the physics: no Simbody here. Every call after construction is [RT]: no allocation.
#pragma once

#include <jointd/hal/backend.hpp>

#include "sim_config.hpp"

#include <cstdint>
#include <random>
#include <span>
#include <vector>

namespace jointd::sim {

class BoardFirmware {
 public:
  BoardFirmware(std::span<const hal::JointInfo> joints, std::size_t boards,
                const SensorParameters& sensors, const CanParameters& can, double gear_ratio,
                double period, std::uint64_t seed);

  // The boards' first measurement, before any period has run; it fills the delay line.
  void start(std::span<const double> positions, std::span<const double> currents);

  // Arming powers the drives: DC motors start at 0 V and servos hold where they are measured.
  void arm() noexcept;
  void disarm() noexcept;
  bool armed() const noexcept { return armed_; }
  void fault(std::uint32_t bits) noexcept;

  // Daemon side: this period's command frames, sent at the next transmit(); the latest reading.
  void write(std::span<const double> commands) noexcept;
  void read(hal::StateFrame& out) const noexcept;

  // Plant side, once per period: transmit() before the physics step, sample() after it.
  void transmit() noexcept;
  double applied(std::size_t joint) const noexcept { return applied_[joint]; }
  void sample(std::span<const double> positions, std::span<const double> currents) noexcept;

 private:
  bool lost() noexcept;
  void measure(std::span<const double> positions, std::span<const double> currents,
               std::span<hal::JointState> into) noexcept;

  std::vector<hal::JointInfo> joints_;
  std::vector<double> resolution_;  // rad per count, per joint
  double current_resolution_;
  double velocity_filter_;
  double period_;
  double loss_probability_;
  std::uint64_t stale_limit_;
  std::mt19937_64 random_;  // frame loss and encoder noise; drawn from only when they are on
  double encoder_noise_;    // rad, σ
  std::normal_distribution<double> unit_normal_;

  bool armed_ = false;
  std::vector<double> written_;      // per joint, the last write() of this period
  std::vector<char> board_written_;  // per board, whether write() was called this period
  std::vector<double> applied_;      // per joint, the command the board acts on

  // Command frames in flight: latency + 1 slots of per-joint values and per-board presence.
  std::size_t command_slots_;
  std::size_t command_next_ = 0;
  std::vector<double> command_values_;
  std::vector<char> command_present_;

  // Board-side encoder state.
  std::vector<std::int64_t> counts_;
  std::vector<double> velocity_estimate_;

  // Status frames in flight: delay + 1 samples.
  std::size_t status_slots_;
  std::size_t status_next_ = 0;
  std::vector<hal::JointState> status_;
  std::vector<hal::JointState> view_;  // what the daemon has received
  std::vector<hal::BoardHealth> health_;
};

}  // namespace jointd::sim
