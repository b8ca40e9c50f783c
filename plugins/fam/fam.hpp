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
  double leak = 0;              // fraction a learning cell forgets per update
  double max_correction = 0.2;  // rad, bound of every cell and of the output
  bool learning = true;
};

struct Counters {
  std::uint64_t updates = 0;          // learning steps applied
  std::uint64_t rejected_inputs = 0;  // ticks with a non-finite input, ignored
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
    bool learn = false;            // motion running and learning not frozen
  };
  // Returns the position correction to add to the desired position this tick.
  double step(const Inputs& in) noexcept;

  void set(const Settings& settings) noexcept { settings_ = settings; }
  const Settings& settings() const noexcept { return settings_; }
  // Forget the queues (not the table): a restart of motion must not credit stale inputs.
  void clear_history() noexcept;

  Table& table() noexcept { return table_; }
  const Table& table() const noexcept { return table_; }
  const Counters& counters() const noexcept { return counters_; }
  void set_updates(std::uint64_t updates) noexcept { counters_.updates = updates; }

  // The observed error eps of the last tick (desired aligned by the sensor delay, minus measured).
  double last_error() const noexcept { return last_error_; }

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
  double last_correction_ = 0;
  double last_error_ = 0;
};

}  // namespace jointd::fam
