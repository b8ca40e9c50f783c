// The Fuzzy Associative Memory of the GuRoo paper (section 3): a phase x error table of position
// corrections with triangular memberships, learning dx += alpha * eps, and the activity queues that
// align the desired position with the delayed measurement and hand the credit for an error to the
// inputs that caused it. All of it is allocation-free after construction; see docs/fam.md.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include <jointd/delay_line.hpp>
#include <jointd/phase_axis.hpp>

namespace jointd::fam {

using plugin::activate_phase;
using plugin::Activation;
using plugin::DelayLine;
using plugin::kMaxDelayTicks;

// Error axis: `sets` centres evenly from -range to +range; beyond the ends it clamps to the end
// set.
Activation activate_error(double error, std::uint32_t sets, double range) noexcept;

enum class UpdateRule : std::uint8_t {
  kEveryActive,  // the paper: each cell with non-zero membership gets alpha * eps
  kWeighted,     // each active cell gets alpha * eps scaled by its membership
  kMaxOnly,      // only the cell of highest membership learns
};

enum class AlphaMode : std::uint8_t {
  kPerUpdate,  // the paper's alpha, applied at every 50 Hz update
  kPerCycle,   // alpha per motion cycle, divided by the updates a cell receives per cycle
};

class Table {
 public:
  Table(std::uint32_t phase_sets, std::uint32_t error_sets, double error_range);

  double evaluate(double phase, double error) const noexcept;
  // Adds `step` to the cells (phase, error) activates, by `rule`; first shrinks them by `leak`
  // (forgetting) and afterwards clamps them to +-limit.
  void learn(double phase, double error, double step, UpdateRule rule, double leak,
             double limit) noexcept;
  void clear() noexcept;

  std::uint32_t phase_sets() const noexcept { return phase_sets_; }
  std::uint32_t error_sets() const noexcept { return error_sets_; }
  double error_range() const noexcept { return error_range_; }
  std::span<const double> cells() const noexcept { return cells_; }
  std::span<double> cells() noexcept { return cells_; }
  double& cell(std::uint32_t phase_set, std::uint32_t error_set) noexcept {
    return cells_[phase_set * error_sets_ + error_set];
  }

 private:
  std::uint32_t phase_sets_;
  std::uint32_t error_sets_;
  double error_range_;
  std::vector<double> cells_;
};

// The member initialisers are the paper's values (section 4) and the plugin's declared defaults.
struct Settings {
  double alpha = 0.2;
  AlphaMode alpha_mode = AlphaMode::kPerUpdate;
  UpdateRule rule = UpdateRule::kEveryActive;
  std::uint32_t sensor_delay_ticks = 0;
  std::uint32_t actuator_delay_ticks = 12;
  double leak = 0;  // fraction a learning cell forgets per update
  // > 0: the leak fades as the motion repeats, scaled by RepeatMeter::scatter_ratio() / this
  // (at most 1); 0: the full leak always.
  double leak_repeat_ratio = 0;
  double max_correction = 0.2;  // rad, bound of every cell and of the output
  bool learning = true;
};

struct Counters {
  std::uint64_t updates = 0;          // learning steps applied
  std::uint64_t rejected_inputs = 0;  // ticks with a non-finite input, ignored
};

// How well the motion repeats, from the error itself: the error's mean over each of `bins` phase
// bins in a cycle against the previous cycle's. A motion that repeats exactly, once learned,
// gives the same error every cycle (a ratio near 0); a table still learning, a changed plant or a
// motion that repeats only roughly (stepping: each foot lands a little differently) changes it.
class RepeatMeter {
 public:
  explicit RepeatMeter(std::uint32_t bins);

  // [RT] One tick's error at `phase` of motion cycle `cycle`; a new cycle closes the last. O(bins)
  // at a cycle's end, O(1) otherwise.
  void add(double phase, std::uint64_t cycle, double error) noexcept;
  // [RT] The motion (re)starts: the cycles before it say nothing of this one.
  void clear() noexcept;
  // The RMS over the bins of the change of their mean from the cycle before the last closed one
  // to it, over the RMS of their mean in it; negative until two whole cycles have closed.
  double scatter_ratio() const noexcept { return scatter_ratio_; }

 private:
  void close_cycle() noexcept;

  std::vector<double> sum_;  // this cycle's, per bin
  std::vector<std::uint32_t> count_;
  std::vector<double> last_mean_;  // the last closed cycle's, per bin
  std::uint64_t cycle_ = 0;
  std::uint32_t closed_ = 0;  // cycles closed since clear(), saturating at 2
  bool started_ = false;
  double scatter_ratio_ = -1;
};

// One joint's FAM with its activity queues (fig. 5), run once per 50 Hz trajectory tick.
class Learner {
 public:
  Learner(std::uint32_t phase_sets, std::uint32_t error_sets, double error_range);

  struct Inputs {
    double phase = 0;
    double position_desired = 0;   // rad, the trajectory's, not yet corrected
    double position_measured = 0;  // rad, as the (delayed) sensor reports it
    double period_ticks = 0;       // ticks per motion cycle, for AlphaMode::kPerCycle
    std::uint64_t cycle = 0;       // motion cycle, for the RepeatMeter
    bool moving = false;           // a cyclic motion runs: phase and cycle are valid
    bool learn = false;            // motion running and learning not frozen
    double rate_scale = 1;         // the supervisor's slow-down: alpha times this
  };
  // Returns the position correction to add to the desired position this tick.
  double step(const Inputs& in) noexcept;

  void set(const Settings& settings) noexcept { settings_ = settings; }
  const Settings& settings() const noexcept { return settings_; }
  // Forget the queues and the cycles measured (not the table): a restart of motion must not
  // credit stale inputs.
  void clear_history() noexcept;

  Table& table() noexcept { return table_; }
  const Table& table() const noexcept { return table_; }
  const Counters& counters() const noexcept { return counters_; }
  void set_updates(std::uint64_t updates) noexcept { counters_.updates = updates; }

  // The observed error eps of the last tick (desired aligned by the sensor delay, minus measured).
  double last_error() const noexcept { return last_error_; }
  // The leak in use: settings().leak, scaled down by how well the motion repeats when
  // leak_repeat_ratio > 0.
  double leak() const noexcept;

 private:
  double step_size(double error, double period_ticks) const noexcept;

  struct PastInput {
    double phase;
    double error;
  };
  Table table_;
  Settings settings_;
  Counters counters_;
  DelayLine<double, kMaxDelayTicks + 1> desired_history_;   // activity queue 1
  DelayLine<PastInput, kMaxDelayTicks + 1> input_history_;  // activity queues 2 and 3
  RepeatMeter repeat_;
  double last_correction_ = 0;
  double last_error_ = 0;
};

}  // namespace jointd::fam
