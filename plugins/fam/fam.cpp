#include "fam.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace jointd::fam {

Activation activate_error(double error, std::uint32_t sets, double range) noexcept {
  const double spacing = 2.0 * range / (sets - 1);
  const double position = std::clamp((error + range) / spacing, 0.0, double(sets - 1));
  const auto lower = std::min(static_cast<std::uint32_t>(position), sets - 2);
  return Activation{{lower, lower + 1}, {lower + 1 - position, position - lower}};
}

Table::Table(std::uint32_t phase_sets, std::uint32_t error_sets, double error_range)
    : phase_sets_(phase_sets),
      error_sets_(error_sets),
      error_range_(error_range),
      cells_(std::size_t{phase_sets} * error_sets, 0.0) {
  if (phase_sets < 2 || error_sets < 2 || !(error_range > 0)) {
    throw std::invalid_argument("a FAM table needs at least 2 x 2 sets and a positive error range");
  }
}

double Table::evaluate(double phase, double error) const noexcept {
  const Activation p = activate_phase(phase, phase_sets_);
  const Activation e = activate_error(error, error_sets_, error_range_);
  double sum = 0;
  for (int i = 0; i < 2; ++i) {
    const double* row = &cells_[std::size_t{p.index[i]} * error_sets_];
    sum +=
        p.membership[i] * (e.membership[0] * row[e.index[0]] + e.membership[1] * row[e.index[1]]);
  }
  return sum;
}

void Table::learn(double phase, double error, double step, UpdateRule rule, double leak,
                  double limit) noexcept {
  const Activation p = activate_phase(phase, phase_sets_);
  const Activation e = activate_error(error, error_sets_, error_range_);
  auto update = [&](std::uint32_t pi, std::uint32_t ei, double amount) {
    double& value = cell(pi, ei);
    value = std::clamp(value * (1.0 - leak) + amount, -limit, limit);
  };
  if (rule == UpdateRule::kMaxOnly) {
    const int best_p = p.membership[1] > p.membership[0] ? 1 : 0;
    const int best_e = e.membership[1] > e.membership[0] ? 1 : 0;
    update(p.index[best_p], e.index[best_e], step);
    return;
  }
  for (int i = 0; i < 2; ++i) {
    for (int j = 0; j < 2; ++j) {
      const double membership = p.membership[i] * e.membership[j];
      if (membership <= 0) continue;
      update(p.index[i], e.index[j], rule == UpdateRule::kWeighted ? step * membership : step);
    }
  }
}

void Table::clear() noexcept {
  std::fill(cells_.begin(), cells_.end(), 0.0);
}

RepeatMeter::RepeatMeter(std::uint32_t bins)
    : sum_(bins, 0.0), count_(bins, 0), last_mean_(bins, 0.0) {}

void RepeatMeter::clear() noexcept {
  std::fill(sum_.begin(), sum_.end(), 0.0);
  std::fill(count_.begin(), count_.end(), 0u);
  started_ = false;
  closed_ = 0;
  scatter_ratio_ = -1;
}

void RepeatMeter::close_cycle() noexcept {
  double change = 0;
  double level = 0;
  bool whole = true;  // every bin seen: a cycle joined part-way (a first one) is not compared
  for (std::size_t b = 0; b < sum_.size(); ++b) {
    whole = whole && count_[b] > 0;
    const double mean = count_[b] > 0 ? sum_[b] / count_[b] : 0.0;
    change += (mean - last_mean_[b]) * (mean - last_mean_[b]);
    level += mean * mean;
    last_mean_[b] = mean;
    sum_[b] = 0;
    count_[b] = 0;
  }
  closed_ = whole ? std::min(closed_ + 1, 2u) : 0u;
  if (closed_ == 2 && level > 0) scatter_ratio_ = std::sqrt(change / level);
}

void RepeatMeter::add(double phase, std::uint64_t cycle, double error) noexcept {
  if (started_ && cycle != cycle_) close_cycle();
  started_ = true;
  cycle_ = cycle;
  const auto bins = static_cast<std::uint32_t>(sum_.size());
  const auto bin =
      std::min(static_cast<std::uint32_t>((phase - std::floor(phase)) * bins), bins - 1);
  sum_[bin] += error;
  ++count_[bin];
}

Learner::Learner(std::uint32_t phase_sets, std::uint32_t error_sets, double error_range)
    : table_(phase_sets, error_sets, error_range), repeat_(phase_sets) {}

void Learner::clear_history() noexcept {
  desired_history_.clear();
  input_history_.clear();
  repeat_.clear();
}

double Learner::leak() const noexcept {
  const double ratio = repeat_.scatter_ratio();
  if (!(settings_.leak_repeat_ratio > 0) || ratio < 0) return settings_.leak;
  return settings_.leak * std::min(1.0, ratio / settings_.leak_repeat_ratio);
}

double Learner::step_size(double error, double period_ticks) const noexcept {
  if (settings_.alpha_mode == AlphaMode::kPerUpdate) return settings_.alpha * error;
  // A phase set spans two spacings of the phase axis: every_active touches a cell on
  // 2 * period / sets updates of a cycle; the membership-weighted rules sum to half that.
  const double sets = table_.phase_sets();
  const double updates_per_cycle =
      (settings_.rule == UpdateRule::kEveryActive ? 2.0 : 1.0) * period_ticks / sets;
  if (!(updates_per_cycle >= 1.0)) return settings_.alpha * error;
  return settings_.alpha * error / updates_per_cycle;
}

double Learner::step(const Inputs& in) noexcept {
  if (!std::isfinite(in.phase) || !std::isfinite(in.position_desired) ||
      !std::isfinite(in.position_measured)) {
    ++counters_.rejected_inputs;
    return last_correction_;
  }
  // Activity queue 1: compare the measurement with the desired position of its own time.
  desired_history_.push(in.position_desired);
  double aligned_desired = in.position_desired;
  const bool aligned = desired_history_.delayed(settings_.sensor_delay_ticks, aligned_desired);
  const double error = aligned_desired - in.position_measured;
  last_error_ = aligned ? error : 0.0;
  if (in.moving && aligned) repeat_.add(in.phase, in.cycle, error);

  // Activity queues 2 and 3: the error seen now is blamed on the inputs of one actuator delay ago.
  input_history_.push(PastInput{in.phase, last_error_});
  PastInput cause{};
  const bool have_cause = input_history_.delayed(settings_.actuator_delay_ticks, cause);
  if (in.learn && settings_.learning && aligned && have_cause) {
    table_.learn(cause.phase, cause.error, in.rate_scale * step_size(error, in.period_ticks),
                 settings_.rule, leak(), settings_.max_correction);
    ++counters_.updates;
  }
  last_correction_ = std::clamp(table_.evaluate(in.phase, last_error_), -settings_.max_correction,
                                settings_.max_correction);
  return last_correction_;
}

}  // namespace jointd::fam
