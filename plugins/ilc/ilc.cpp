#include "ilc.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace jointd::ilc {

HarmonicBasis::HarmonicBasis(std::uint32_t nodes)
    : nodes_(nodes),
      cos_(std::size_t{kMaxHarmonics} * nodes),
      sin_(std::size_t{kMaxHarmonics} * nodes) {
  if (nodes < kMinNodes) {
    throw std::invalid_argument("an ILC table needs at least 17 nodes (twice the harmonics + 1)");
  }
  for (std::uint32_t k = 1; k <= kMaxHarmonics; ++k) {
    for (std::uint32_t n = 0; n < nodes; ++n) {
      const double angle = 2 * std::numbers::pi * k * n / nodes;
      cos_[(k - 1) * nodes + n] = std::cos(angle);
      sin_[(k - 1) * nodes + n] = std::sin(angle);
    }
  }
}

Spectrum HarmonicBasis::analyse(std::span<const double> table,
                                std::uint32_t harmonics) const noexcept {
  Spectrum s;
  double sum = 0;
  for (double x : table) sum += x;
  s.cosine[0] = sum / nodes_;
  const double scale = 2.0 / nodes_;
  for (std::uint32_t k = 1; k <= std::min(harmonics, kMaxHarmonics); ++k) {
    const double* c = &cos_[std::size_t{k - 1} * nodes_];
    const double* si = &sin_[std::size_t{k - 1} * nodes_];
    double a = 0;
    double b = 0;
    for (std::uint32_t n = 0; n < nodes_; ++n) {
      a += table[n] * c[n];
      b += table[n] * si[n];
    }
    s.cosine[k] = scale * a;
    s.sine[k] = scale * b;
  }
  return s;
}

void HarmonicBasis::synthesise(const Spectrum& spectrum, std::uint32_t harmonics,
                               std::span<double> table) const noexcept {
  std::fill(table.begin(), table.end(), spectrum.cosine[0]);
  for (std::uint32_t k = 1; k <= std::min(harmonics, kMaxHarmonics); ++k) {
    const double* c = &cos_[std::size_t{k - 1} * nodes_];
    const double* si = &sin_[std::size_t{k - 1} * nodes_];
    for (std::uint32_t n = 0; n < nodes_; ++n) {
      table[n] += spectrum.cosine[k] * c[n] + spectrum.sine[k] * si[n];
    }
  }
}

void HarmonicBasis::project(std::span<const double> in, std::uint32_t harmonics,
                            std::span<double> out) const noexcept {
  synthesise(analyse(in, harmonics), harmonics, out);
}

Spectrum shifted(const Spectrum& spectrum, std::uint32_t harmonics, double shift) noexcept {
  Spectrum out;
  out.cosine[0] = spectrum.cosine[0];
  for (std::uint32_t k = 1; k <= std::min(harmonics, kMaxHarmonics); ++k) {
    const double angle = 2 * std::numbers::pi * k * shift;
    const double c = std::cos(angle);
    const double s = std::sin(angle);
    out.cosine[k] = spectrum.cosine[k] * c + spectrum.sine[k] * s;
    out.sine[k] = spectrum.sine[k] * c - spectrum.cosine[k] * s;
  }
  return out;
}

Learner::Learner(std::uint32_t nodes)
    : basis_(nodes),
      table_(nodes, 0.0),
      error_sums_(nodes, 0.0),
      weights_(nodes, 0.0),
      node_errors_(nodes, 0.0),
      target_(nodes, 0.0) {}

void Learner::restart() noexcept {
  sensor_queue_.clear();
  in_cycle_ = false;
}

void Learner::clear_cycle() noexcept {
  std::fill(error_sums_.begin(), error_sums_.end(), 0.0);
  std::fill(weights_.begin(), weights_.end(), 0.0);
  cycle_samples_ = 0;
  cycle_period_ticks_ = 0;
}

double Learner::evaluate(double phase) const noexcept {
  const plugin::Activation a = plugin::activate_phase(phase, nodes());
  const double value = a.membership[0] * table_[a.index[0]] + a.membership[1] * table_[a.index[1]];
  return std::clamp(value, -settings_.max_correction, settings_.max_correction);
}

void Learner::learn(std::span<const double> node_errors, double lead_phase,
                    double gain_scale) noexcept {
  const std::uint32_t h = std::min(settings_.harmonics, kMaxHarmonics);
  // Q is linear: Q(u + L e) = Q(u) + L Q(e), and the lead is a rotation of e's harmonics.
  Spectrum next = basis_.analyse(table_, h);
  const Spectrum error = shifted(basis_.analyse(node_errors, h), h, lead_phase);
  const double gain = gain_scale * settings_.learning_gain;
  for (std::uint32_t k = 0; k <= h; ++k) {
    next.cosine[k] += gain * error.cosine[k];
    next.sine[k] += gain * error.sine[k];
  }
  basis_.synthesise(next, h, target_);
  const double rate = settings_.rate_limit;
  const double limit = settings_.max_correction;
  for (std::uint32_t n = 0; n < nodes(); ++n) {
    double delta = target_[n] - table_[n];
    if (std::abs(delta) > rate) {
      delta = std::copysign(rate, delta);
      ++counters_.rate_limited;
    }
    double value = table_[n] + delta;
    if (std::abs(value) > limit) {
      value = std::copysign(limit, value);
      ++counters_.clamped;
    }
    table_[n] = value;
  }
  ++counters_.updates;
}

void Learner::finish_cycle(std::uint64_t next_cycle, bool may_learn, double gain_scale) noexcept {
  const bool consecutive = next_cycle == cycle_ + 1;
  const bool full = cycle_period_ticks_ > 0 &&
                    static_cast<double>(cycle_samples_) >= kMinCycleFill * cycle_period_ticks_ &&
                    std::all_of(weights_.begin(), weights_.end(), [](double w) { return w > 0; });
  if (may_learn && consecutive && cycle_usable_ && full) {
    for (std::uint32_t n = 0; n < nodes(); ++n) node_errors_[n] = error_sums_[n] / weights_[n];
    learn(node_errors_, settings_.lead_ticks / cycle_period_ticks_, gain_scale);
  } else {
    ++counters_.skipped_cycles;
  }
  clear_cycle();
  cycle_ = next_cycle;
  // After a jump (a new trajectory, a skipped cycle) the cycle now starting is a first cycle.
  cycle_usable_ = consecutive;
}

double Learner::step(const Inputs& in) noexcept {
  if (!std::isfinite(in.phase) || !std::isfinite(in.position_desired) ||
      !std::isfinite(in.position_measured) || !std::isfinite(in.period_ticks)) {
    ++counters_.rejected_inputs;
    cycle_usable_ = false;
    return last_correction_;
  }
  if (!in.moving) {
    restart();
  } else {
    bool new_cycle = true;
    if (!in_cycle_) {
      // The first cycle of a motion, likely entered mid-way and carrying the start's transient.
      clear_cycle();
      cycle_ = in.cycle;
      in_cycle_ = true;
      cycle_usable_ = false;
    } else if (in.cycle != cycle_) {
      // Frozen at the boundary (a supervisor's roll-back, say): the table stays as it is given.
      finish_cycle(in.cycle, !in.frozen && settings_.learning, in.rate_scale);
    } else {
      new_cycle = false;
    }
    if (new_cycle) cycle_period_ticks_ = in.period_ticks;
    if (in.period_ticks != cycle_period_ticks_ || in.frozen || !settings_.learning) {
      cycle_usable_ = false;
    }
    // Queue 1: the measurement is compared with the desired position of its own time, and the
    // error belongs to the phase of that time.
    sensor_queue_.push(Sample{in.phase, in.position_desired});
    Sample aligned{};
    if (cycle_usable_ && sensor_queue_.delayed(settings_.sensor_delay_ticks, aligned)) {
      const plugin::Activation a = plugin::activate_phase(aligned.phase, nodes());
      const double error = aligned.desired - in.position_measured;
      for (int i = 0; i < 2; ++i) {
        error_sums_[a.index[i]] += a.membership[i] * error;
        weights_[a.index[i]] += a.membership[i];
      }
      ++cycle_samples_;
    }
  }
  last_correction_ = evaluate(in.phase);
  return last_correction_;
}

}  // namespace jointd::ilc
