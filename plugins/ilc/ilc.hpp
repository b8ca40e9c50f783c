// A band-limited, phase-indexed iterative learning controller: a table of position corrections on
// N nodes of the wrapping motion phase (triangular memberships, as FAM's phase axis), updated once
// per motion cycle as u <- clamp(Q(u + L * e(phi + lead))), where e is the cycle's error averaged
// per node and Q keeps only Fourier harmonics 0..H of the table. Allocation-free after
// construction; see docs/ilc.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <jointd/delay_line.hpp>
#include <jointd/phase_axis.hpp>

namespace jointd::ilc {

// Q's band: a table may keep harmonics 0..kMaxHarmonics. The basis for all of them is built once,
// so the band can change at runtime without allocating.
inline constexpr std::uint32_t kMaxHarmonics = 8;
// Harmonics k < nodes / 2 are orthogonal on the nodes; below this a band of kMaxHarmonics is not.
inline constexpr std::uint32_t kMinNodes = 2 * kMaxHarmonics + 1;
inline constexpr std::uint32_t kMaxDelayTicks = plugin::kMaxDelayTicks;
// A cycle whose usable samples fall short of this share of its ticks (a stop, a start mid-cycle,
// the sensor queue still filling) says too little about the cycle to learn from.
inline constexpr double kMinCycleFill = 0.9;

// Fourier coefficients of a node table: x_n ~ cosine[0] + sum_k cosine[k] cos(2 pi k n / N) +
// sine[k] sin(2 pi k n / N). sine[0] is always 0.
struct Spectrum {
  std::array<double, kMaxHarmonics + 1> cosine{};
  std::array<double, kMaxHarmonics + 1> sine{};
};

// The discrete Fourier basis of harmonics 0..kMaxHarmonics on `nodes` evenly spaced phases.
class HarmonicBasis {
 public:
  explicit HarmonicBasis(std::uint32_t nodes);

  std::uint32_t nodes() const noexcept { return nodes_; }
  // Coefficients of harmonics 0..harmonics of `table` (nodes values); higher ones are zero.
  Spectrum analyse(std::span<const double> table, std::uint32_t harmonics) const noexcept;
  // The node table of harmonics 0..harmonics of `spectrum`, written into `table`.
  void synthesise(const Spectrum& spectrum, std::uint32_t harmonics,
                  std::span<double> table) const noexcept;
  // Q: the orthogonal projection of `in` onto harmonics 0..harmonics, into `out` (may alias).
  void project(std::span<const double> in, std::uint32_t harmonics,
               std::span<double> out) const noexcept;

 private:
  std::uint32_t nodes_;
  std::vector<double> cos_;  // [k - 1][n], k = 1..kMaxHarmonics
  std::vector<double> sin_;
};

// The spectrum of x(phi + shift) given that of x(phi): each harmonic k rotated by 2 pi k shift.
// This is the exact shift of the band-limited table, with no interpolation loss.
Spectrum shifted(const Spectrum& spectrum, std::uint32_t harmonics, double shift) noexcept;

// The member initialisers are the plugin's declared defaults (docs/ilc.md gives the reasons).
struct Settings {
  std::uint32_t harmonics = 2;    // H: Q keeps harmonics 0..H
  double learning_gain = 0.3;     // L
  std::uint32_t lead_ticks = 12;  // the error is read this far ahead (actuator delay)
  std::uint32_t sensor_delay_ticks = 0;
  double max_correction = 0.2;  // rad, bound of every node and of the output
  double rate_limit = 0.02;     // rad per cycle, bound of |delta u| per node and update
  bool learning = true;
};

struct Counters {
  std::uint64_t updates = 0;          // cycles learned from
  std::uint64_t skipped_cycles = 0;   // finished cycles not used (first, frozen, sparse, ...)
  std::uint64_t rejected_inputs = 0;  // ticks with a non-finite input, ignored
  std::uint64_t rate_limited = 0;     // node updates cut by the rate limit
  std::uint64_t clamped = 0;          // node updates cut by max_correction
};

// One joint's ILC, run once per trajectory tick.
class Learner {
 public:
  explicit Learner(std::uint32_t nodes);

  struct Inputs {
    double phase = 0;
    double position_desired = 0;   // rad, the trajectory's, not yet corrected
    double position_measured = 0;  // rad, as the (delayed) sensor reports it
    double period_ticks = 0;       // ticks per motion cycle
    std::uint64_t cycle = 0;       // index of the motion cycle
    bool moving = false;           // a cyclic motion is running and `phase` is valid
    bool frozen = false;           // keep the output, do not learn
    double rate_scale = 1;         // the supervisor's slow-down at the cycle's end: L times this
  };
  // Returns the position correction to add to the desired position this tick. In the first tick
  // of a new cycle it first learns from the cycle that just ended, if that cycle is usable and
  // this tick is not frozen.
  double step(const Inputs& in) noexcept;

  void set(const Settings& settings) noexcept { settings_ = settings; }
  const Settings& settings() const noexcept { return settings_; }

  // A (re)start: forget the sensor queue and the cycle in progress; the first cycle seen from
  // now on is not learned from.
  void restart() noexcept;
  // The cycle in progress was measured with another table (reset, roll-back, import): its errors
  // say nothing about the table now in place, so it is not learned from.
  void discard_cycle() noexcept { cycle_usable_ = false; }

  // The per-cycle update from the cycle's error per node (nodes values), with the error read
  // `lead_phase` of a cycle ahead, at `gain_scale` times the learning gain. Public so that tests
  // and benchmarks can drive it directly.
  void learn(std::span<const double> node_errors, double lead_phase,
             double gain_scale = 1) noexcept;

  std::uint32_t nodes() const noexcept { return basis_.nodes(); }
  // The correction the table gives at `phase`: its nodes interpolated by membership.
  double evaluate(double phase) const noexcept;
  std::span<const double> table() const noexcept { return table_; }
  std::span<double> table() noexcept { return table_; }
  const Counters& counters() const noexcept { return counters_; }
  void set_updates(std::uint64_t updates) noexcept { counters_.updates = updates; }

 private:
  void finish_cycle(std::uint64_t next_cycle, bool may_learn, double gain_scale) noexcept;
  void clear_cycle() noexcept;

  struct Sample {
    double phase;
    double desired;
  };
  HarmonicBasis basis_;
  Settings settings_;
  Counters counters_;
  std::vector<double> table_;
  // The cycle in progress: membership-weighted error sums and weights per node.
  std::vector<double> error_sums_;
  std::vector<double> weights_;
  std::vector<double> node_errors_;  // the cycle's mean error per node
  std::vector<double> target_;       // Q(u + L e), before the rate limit and clamp
  std::size_t cycle_samples_ = 0;
  double cycle_period_ticks_ = 0;
  std::uint64_t cycle_ = 0;
  bool in_cycle_ = false;      // cycle_ is the index of a cycle being accumulated
  bool cycle_usable_ = false;  // every tick so far could learn, and it is not the first cycle
  plugin::DelayLine<Sample, kMaxDelayTicks + 1> sensor_queue_;
  double last_correction_ = 0;
};

}  // namespace jointd::ilc
