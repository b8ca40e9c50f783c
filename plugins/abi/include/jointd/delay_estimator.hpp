// The actuator delay of a joint, measured on line from the loop's own command and response, for
// the learners whose credit assignment needs it (FAM's actuator queue, ILC's lead): the lag, in
// ticks of the task that feeds it, at which the command's change of slope best explains the
// response's — the peak of the normalised cross-correlation of their second differences. A slow
// cyclic motion, and its first differences, correlate with themselves at every lag, and their
// peak is the loop's lag at the motion's frequency, moved by how the load shapes the response;
// the second differences are what the loop adds tick by tick (its feedback's corrections), and
// their peak is the dead time. Header-only, allocation-free, [RT]: a tick costs O(max_lag)
// multiply-adds, and the estimate an O(max_lag) search at the end of a window.
#pragma once

#include <array>
#include <cmath>
#include <cstddef>
#include <cstdint>

#include <jointd/controller_abi.h>
#include <jointd/delay_line.hpp>

namespace jointd::plugin {

struct DelayEstimate {
  std::uint32_t delay_ticks = 0;  // the lag of the peak
  double confidence = 0;          // the peak's normalised correlation, -1..1
  std::uint32_t samples = 0;      // ticks the window held
};

class DelayEstimator {
 public:
  static constexpr std::size_t kMaxLag = kMaxDelayTicks;

  // [RT] Starts a new window over lags 1..max_lag (at most kMaxLag); the last estimate stays
  // until the window gives one.
  void restart(std::uint32_t max_lag) noexcept {
    max_lag_ = max_lag < kMaxLag ? max_lag : kMaxLag;
    history_.clear();
    history_ticks_ = 0;
    cross_.fill(0);
    command_energy_.fill(0);
    response_energy_ = 0;
    samples_ = 0;
    have_last_ = false;
    differenced_ = 0;
  }

  // [RT] One tick: `command` is what the last tick sent (in force since then), `response` what is
  // measured now. Lag k pairs this response's second difference with that of the command sent k
  // ticks ago (k >= 1). A tick counts once max_lag of the command's are known, so that every lag
  // is summed over the same ticks.
  void observe(double command, double response) noexcept {
    if (!std::isfinite(command) || !std::isfinite(response)) return;
    const bool had_last = have_last_;
    const double command_slope = command - last_command_;
    const double response_slope = response - last_response_;
    const double command_change = command_slope - last_command_slope_;
    const double change = response_slope - last_response_slope_;
    last_command_ = command;
    last_response_ = response;
    last_command_slope_ = command_slope;
    last_response_slope_ = response_slope;
    have_last_ = true;
    if (!had_last || ++differenced_ < 2) return;
    history_.push(command_change);
    if (history_ticks_ < max_lag_) {
      ++history_ticks_;
      return;
    }
    for (std::size_t lag = 1; lag <= max_lag_; ++lag) {
      double sent = 0;
      history_.delayed(lag - 1, sent);
      cross_[lag] += sent * change;
      command_energy_[lag] += sent * sent;
    }
    response_energy_ += change * change;
    ++samples_;
  }

  // [RT] Closes the window: true, with the estimate, when it held at least `min_samples` ticks
  // in which both signals changed; the window then restarts. O(max_lag).
  bool finish(std::uint32_t min_samples) noexcept {
    if (samples_ < min_samples || !(response_energy_ > 0)) return false;
    double best = -2;
    std::uint32_t best_lag = 0;
    for (std::size_t lag = 1; lag <= max_lag_; ++lag) {
      if (!(command_energy_[lag] > 0)) continue;
      const double r = cross_[lag] / std::sqrt(command_energy_[lag] * response_energy_);
      if (r > best) {
        best = r;
        best_lag = static_cast<std::uint32_t>(lag);
      }
    }
    if (best_lag == 0) return false;
    estimate_ = DelayEstimate{best_lag, best, samples_};
    ++estimates_;
    restart(max_lag_);
    return true;
  }

  std::uint32_t samples() const noexcept { return samples_; }
  // The last estimate; estimates() counts them (0: none yet).
  const DelayEstimate& estimate() const noexcept { return estimate_; }
  std::uint32_t estimates() const noexcept { return estimates_; }

 private:
  DelayLine<double, kMaxLag> history_;  // the command's second differences, newest first
  std::array<double, kMaxLag + 1> cross_{};
  std::array<double, kMaxLag + 1> command_energy_{};
  double response_energy_ = 0;
  double last_command_ = 0;
  double last_response_ = 0;
  double last_command_slope_ = 0;
  double last_response_slope_ = 0;
  std::uint32_t differenced_ = 0;
  std::uint32_t max_lag_ = kMaxLag;
  std::uint32_t history_ticks_ = 0;
  std::uint32_t samples_ = 0;
  bool have_last_ = false;
  DelayEstimate estimate_;
  std::uint32_t estimates_ = 0;
};

// A learner's measured actuator delay (an `auto` parameter, JOINTD_PARAM_AUTO): from the velocity
// set-point the loop formed in the last tick (io.velocity_setpoint as a trajectory-rate stage
// finds it) and the velocity measured now, over a window that starts at activation and closes at
// the end of the first motion cycle — the settle and the supervisor's warm-up — or, after a
// roll-back, at the end of the trial cycle. It measures whether or not the parameter is auto, so
// a hand-set value can be compared with what it would measure.
class AutoDelay {
 public:
  // The lags searched: 0.64 s at 50 Hz, beyond any bus and loop of GuRoo's (the activity queue
  // the paper chose is 12).
  static constexpr std::uint32_t kMaxLag = 32;
  // A window shorter than this (1 s at 50 Hz) gives no estimate and stays open.
  static constexpr std::uint32_t kMinSamples = 50;

  void set_auto(bool on) noexcept { auto_ = on; }
  bool is_auto() const noexcept { return auto_; }
  // A delay to learn with: a hand-set one, or an auto one measured.
  bool known() const noexcept { return !auto_ || estimator_.estimates() > 0; }
  std::uint32_t ticks() const noexcept { return estimator_.estimate().delay_ticks; }

  // [RT] Opens a new window (activation, a roll-back); the last estimate stays in use meanwhile.
  void restart() noexcept {
    estimator_.restart(kMaxLag);
    open_ = true;
    saw_cycle_ = false;
  }

  // [RT] One tick; true when it closed the window with a new estimate.
  bool observe(const jointd_joint_signals& io) noexcept {
    if (!open_) return false;
    estimator_.observe(io.velocity_setpoint, io.velocity_measured);
    if ((io.flags & JOINTD_SIGNAL_MOTION_ACTIVE) == 0u) return false;
    if (!saw_cycle_) {
      saw_cycle_ = true;
      cycle_ = io.motion_cycle;
      return false;
    }
    if (io.motion_cycle == cycle_) return false;
    cycle_ = io.motion_cycle;
    if (!estimator_.finish(kMinSamples)) return false;
    made_in_cycle_ = io.motion_cycle;
    open_ = false;
    return true;
  }

  // The last estimate for the daemon (jointd_learner_ops::delay_estimate); false before one.
  bool report(jointd_delay_estimate& out) const noexcept {
    if (estimator_.estimates() == 0) return false;
    const DelayEstimate& e = estimator_.estimate();
    out = jointd_delay_estimate{e.delay_ticks, e.confidence, e.samples, estimator_.estimates(),
                                made_in_cycle_};
    return true;
  }

 private:
  DelayEstimator estimator_;
  bool auto_ = false;
  bool open_ = false;
  bool saw_cycle_ = false;
  std::uint64_t cycle_ = 0;
  std::uint64_t made_in_cycle_ = 0;
};

}  // namespace jointd::plugin
