// The feet's load cells as a sensor board would report them (hal.sim.foot_sensors): each cell's
// reading is the true normal force of its contact sphere plus the offset and seeded Gaussian noise,
// clamped to [0, saturation], and reaches the daemon delay_ticks periods late.
//
// Not the physics: the plant gives the true forces. Every call after construction is [RT].
#pragma once

#include <jointd/hal/backend.hpp>
#include <jointd/sim/foot_sensors.hpp>

#include <cstdint>
#include <random>
#include <span>
#include <vector>

namespace jointd::sim {

class LoadCells {
 public:
  LoadCells(std::span<const hal::FootInfo> feet, const FootSensorSettings& settings,
            std::uint64_t seed);

  // The cells' first measurement, before any period has run: it fills the delay line.
  void start(std::span<const hal::FootState> truth) noexcept;
  // Once per period, after the physics step: the true normal forces, per foot and cell.
  void sample(std::span<const hal::FootState> truth) noexcept;
  // The reading delay_ticks periods old, into `out` (at most as many feet as it holds).
  void read(std::span<hal::FootState> out) const noexcept;

 private:
  void measure(std::span<const hal::FootState> truth, std::span<hal::FootState> into) noexcept;

  std::vector<std::size_t> cells_;  // per foot
  FootSensorSettings settings_;
  std::mt19937_64 random_;  // drawn from only when noise_n > 0
  std::normal_distribution<double> unit_normal_;

  // delay_ticks + 1 samples of every foot; the oldest is what the daemon reads.
  std::size_t slots_;
  std::size_t next_ = 0;
  std::vector<hal::FootState> samples_;
};

}  // namespace jointd::sim
