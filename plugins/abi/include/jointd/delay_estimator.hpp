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

#include <algorithm>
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

// The normalised cross-correlation of a command and a later response over lags 1..max_lag, and
// its peak. [RT]: O(max_lag) a sample and a search, no allocation.
class LagCorrelation {
 public:
  static constexpr std::size_t kMaxLag = kMaxDelayTicks;

  // [RT] A new window over lags 1..max_lag (at most kMaxLag).
  void restart(std::uint32_t max_lag) noexcept {
    max_lag_ = max_lag < kMaxLag ? max_lag : kMaxLag;
    break_history();
    cross_.fill(0);
    command_energy_.fill(0);
    response_energy_ = 0;
    samples_ = 0;
  }
  // [RT] The commands so far are not followed by the next responses (a gap in the signals).
  void break_history() noexcept {
    history_.clear();
    history_ticks_ = 0;
  }
  // [RT] `command` is the newest (lag 1 of `response`). A sample counts once max_lag commands are
  // known, so that every lag is summed over the same samples.
  void add(double command, double response) noexcept {
    history_.push(command);
    if (history_ticks_ < max_lag_) {
      ++history_ticks_;
      return;
    }
    for (std::size_t lag = 1; lag <= max_lag_; ++lag) {
      double sent = 0;
      history_.delayed(lag - 1, sent);
      cross_[lag] += sent * response;
      command_energy_[lag] += sent * sent;
    }
    response_energy_ += response * response;
    ++samples_;
  }
  // [RT] The peak over the window, when it held at least `min_samples` in which both signals
  // changed. O(max_lag).
  bool peak(std::uint32_t min_samples, DelayEstimate& out) const noexcept {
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
    out = DelayEstimate{best_lag, best, samples_};
    return true;
  }
  std::uint32_t samples() const noexcept { return samples_; }
  std::uint32_t max_lag() const noexcept { return max_lag_; }
  // The least-squares gain of the response on the command at `lag` (1..max_lag): how much
  // response a unit of command explains there.
  double gain(std::uint32_t lag) const noexcept {
    return lag >= 1 && lag <= max_lag_ && command_energy_[lag] > 0
               ? cross_[lag] / command_energy_[lag]
               : 0.0;
  }

 private:
  DelayLine<double, kMaxLag> history_;  // the commands, newest first
  std::array<double, kMaxLag + 1> cross_{};
  std::array<double, kMaxLag + 1> command_energy_{};
  double response_energy_ = 0;
  std::uint32_t max_lag_ = kMaxLag;
  std::uint32_t history_ticks_ = 0;
  std::uint32_t samples_ = 0;
};

// The dead time: the lag of the peak correlation of the command's and the response's second
// differences.
class DelayEstimator {
 public:
  static constexpr std::size_t kMaxLag = LagCorrelation::kMaxLag;

  // [RT] Starts a new window over lags 1..max_lag (at most kMaxLag); the last estimate stays
  // until the window gives one.
  void restart(std::uint32_t max_lag) noexcept {
    correlation_.restart(max_lag);
    have_last_ = false;
    differenced_ = 0;
  }

  // [RT] One tick: `command` is what the last tick sent (in force since then), `response` what is
  // measured now. Lag k pairs this response's second difference with that of the command sent k
  // ticks ago (k >= 1).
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
    correlation_.add(command_change, change);
  }

  // [RT] Closes the window: true, with the estimate, when it held at least `min_samples` ticks
  // in which both signals changed; the window then restarts. O(max_lag).
  bool finish(std::uint32_t min_samples) noexcept {
    if (!correlation_.peak(min_samples, estimate_)) return false;
    ++estimates_;
    restart(correlation_.max_lag());
    return true;
  }

  std::uint32_t samples() const noexcept { return correlation_.samples(); }
  // The last estimate; estimates() counts them (0: none yet).
  const DelayEstimate& estimate() const noexcept { return estimate_; }
  std::uint32_t estimates() const noexcept { return estimates_; }

 private:
  LagCorrelation correlation_;
  double last_command_ = 0;
  double last_response_ = 0;
  double last_command_slope_ = 0;
  double last_response_slope_ = 0;
  std::uint32_t differenced_ = 0;
  bool have_last_ = false;
  DelayEstimate estimate_;
  std::uint32_t estimates_ = 0;
};

// The closed loop's answer to a change of the learner's own correction. The motion repeats, so
// from one cycle to the next the change of the error at a tick of the cycle is the loop's answer
// to the changes of the correction before it (the learner's learning, a roll-back's) and to
// whatever else changed (a coupled joint's learning, the plant). The lag at which the
// correction's change best explains the error's fall is the one a learner's credit must look back
// by: the dead time plus the time the position loop takes to close, at the frequencies the
// learner changes its correction at — what a step during the settle cannot show on GuRoo, where
// the settle's own blend moves the error by 6–27 mrad (docs/results.md, 14). [RT]: O(max_lag) a
// tick, a cycle of samples held in fixed buffers, no allocation.
class AnswerLag {
 public:
  // Longer cycles (41 s at 50 Hz) are not compared.
  static constexpr std::uint32_t kMaxCycleTicks = 2048;

  // [RT] A new window over lags 1..max_lag; the cycle recorded before stays the reference.
  void restart(std::uint32_t max_lag) noexcept { correlation_.restart(max_lag); }

  // [RT] One tick: `error` (desired - measured position) now, `last_correction` what the learner
  // added in the last tick. True at the first tick of a new motion cycle (the caller may then
  // read the window's peak).
  bool observe(const jointd_joint_signals& io, double last_correction) noexcept {
    if ((io.flags & JOINTD_SIGNAL_MOTION_ACTIVE) == 0u) {
      reference_ticks_ = 0;
      whole_ = true;  // a motion that starts now starts a whole cycle
      started_ = false;
      correlation_.break_history();
      return false;
    }
    bool new_cycle = false;
    if (!started_ || io.motion_cycle != cycle_) {
      reference_ticks_ = started_ && whole_ ? ticks_ : 0;
      whole_ = whole_ || started_;
      new_cycle = started_;
      started_ = true;
      cycle_ = io.motion_cycle;
      ticks_ = 0;
    }
    const double error = io.position_desired - io.position_measured;
    if (ticks_ >= kMaxCycleTicks || !std::isfinite(error) || !std::isfinite(last_correction)) {
      whole_ = false;
      correlation_.break_history();
      return new_cycle;
    }
    Sample& sample = samples_[ticks_];
    if (ticks_ < reference_ticks_) {
      correlation_.add(last_correction - sample.correction, sample.error - error);
    } else {
      correlation_.break_history();
    }
    sample = Sample{last_correction, error};
    ++ticks_;
    return new_cycle;
  }
  LagCorrelation& correlation() noexcept { return correlation_; }

 private:
  struct Sample {
    double correction;
    double error;
  };
  std::array<Sample, kMaxCycleTicks> samples_{};  // the last cycle's, overwritten tick by tick
  LagCorrelation correlation_;
  std::uint64_t cycle_ = 0;
  std::uint32_t ticks_ = 0;            // into this cycle
  std::uint32_t reference_ticks_ = 0;  // the last cycle's recorded length, 0: none to compare
  bool whole_ = false;                 // this cycle is recorded from its first tick
  bool started_ = false;
};

// A learner's measured actuator delay (an `auto` parameter, JOINTD_PARAM_AUTO). On `auto` the
// learner uses its default (the paper's 12), and reports no estimate, until the loop's answer
// (AnswerLag, measured over every cycle) is identified: a cycle's answer is taken when the
// correction's change explains most of the error's change — it correlates by at least
// kMinAnswerCorrelation, better than the one in use (the estimate settles on the cycles that show
// it best, as the error repeats better once learning converges), at a gain within kMaxAnswerGain
// of 1 (the position loop follows a slow correction one to one; a larger gain is a change of the
// error that is mostly another's doing, stepping's cycle-to-cycle scatter, and the lag where it
// correlates is the learner's own echo). A roll-back lowers the bar again (its trial cycle against
// the cycle rolled back from: the plant may have changed). A learner may set a floor under the
// answer it uses (FAM: the spacing of its phase sets, docs/results.md 14). A hand-set delay is
// compared with the dead time instead: from the velocity set-point the loop formed in the last
// tick (io.velocity_setpoint as a trajectory-rate stage finds it) and the velocity measured now,
// over a window that starts at activation and closes at the end of the first motion cycle — the
// settle and the supervisor's warm-up — or, after a roll-back, at the end of the trial cycle.
class AutoDelay {
 public:
  // The lags searched: 0.64 s at 50 Hz, beyond any bus and loop of GuRoo's (the activity queue
  // the paper chose is 12).
  static constexpr std::uint32_t kMaxLag = 32;
  // A window shorter than this (1 s at 50 Hz) gives no estimate and stays open.
  static constexpr std::uint32_t kMinSamples = 50;
  // Below this (r^2 = 0.81) the error's change is not mostly the correction's doing: the
  // crouch's answers correlate by 0.96-1.00, stepping's cycles by 0.2-0.9 (docs/results.md 14).
  static constexpr double kMinAnswerCorrelation = 0.9;
  // The error's change per unit of the correction's change at the answer's lag, its own answer:
  // 0.6-1.3 on the crouch's pitch joints, 1.5-7.7 on stepping, where the error's change is the
  // cycle-to-cycle scatter (docs/results.md 14).
  static constexpr double kMaxAnswerGain = 1.5;

  // `default_ticks`: the learner's delay until the loop's answer is identified.
  explicit AutoDelay(std::uint32_t default_ticks) noexcept : default_ticks_(default_ticks) {}

  void set_auto(bool on) noexcept { auto_ = on; }
  bool is_auto() const noexcept { return auto_; }
  // The delay to use on auto: the loop's answer, at least the floor, once identified.
  std::uint32_t ticks() const noexcept {
    return answered_ ? std::max(estimate_.delay_ticks, floor_) : default_ticks_;
  }
  // [RT] The least answer the learner can use, in ticks.
  void set_floor(std::uint32_t ticks) noexcept { floor_ = ticks; }

  // [RT] Opens a new window (activation, a roll-back); the last estimate stays in use meanwhile.
  void restart() noexcept {
    estimator_.restart(kMaxLag);
    open_ = true;
    saw_cycle_ = false;
    answer_.restart(kMaxLag);
    answer_bar_ = kMinAnswerCorrelation;
    answer_fresh_ = true;
  }

  // [RT] One tick, before the learner's; true when it made a new estimate.
  bool observe(const jointd_joint_signals& io) noexcept {
    return auto_ ? observe_answer(io) : observe_dead_time(io);
  }
  // [RT] What the learner added to the correction this tick.
  void applied(double correction) noexcept { last_correction_ = correction; }

  // The last estimate for the daemon (jointd_learner_ops::delay_estimate): a hand-set delay's
  // dead time, an auto one's answer in use; false before one.
  bool report(jointd_delay_estimate& out) const noexcept {
    if (count_ == 0 || (auto_ && !answered_)) return false;
    out = jointd_delay_estimate{answered_ ? ticks() : estimate_.delay_ticks, estimate_.confidence,
                                estimate_.samples, count_, made_in_cycle_};
    return true;
  }

 private:
  bool observe_answer(const jointd_joint_signals& io) noexcept {
    if (!answer_.observe(io, last_correction_)) return false;
    DelayEstimate e;
    const LagCorrelation& correlation = answer_.correlation();
    const bool answered = correlation.peak(kMinSamples, e) && e.confidence >= answer_bar_ &&
                          own_answer(correlation.gain(e.delay_ticks));
    answer_.restart(kMaxLag);
    if (!answered) return false;
    answer_bar_ = e.confidence;
    // A first answer (since activation, a roll-back) is reported whatever it is, a later one when
    // it moves the delay in use.
    const bool changed = answer_fresh_ || std::max(e.delay_ticks, floor_) != ticks();
    answer_fresh_ = false;
    answered_ = true;
    return changed && made(e, io.motion_cycle);
  }

  static bool own_answer(double gain) noexcept {
    return gain * kMaxAnswerGain >= 1.0 && gain <= kMaxAnswerGain;
  }

  bool observe_dead_time(const jointd_joint_signals& io) noexcept {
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
    open_ = false;
    return made(estimator_.estimate(), io.motion_cycle);
  }

  bool made(const DelayEstimate& e, std::uint64_t cycle) noexcept {
    estimate_ = e;
    ++count_;
    made_in_cycle_ = cycle;
    return true;
  }

  DelayEstimator estimator_;
  AnswerLag answer_;
  DelayEstimate estimate_;
  std::uint32_t count_ = 0;
  std::uint32_t default_ticks_;
  std::uint32_t floor_ = 0;
  double last_correction_ = 0;
  bool auto_ = false;
  bool open_ = false;
  double answer_bar_ = kMinAnswerCorrelation;  // what a cycle's answer must correlate by
  bool answered_ = false;                      // the answer replaces the default for good
  bool answer_fresh_ = true;
  bool saw_cycle_ = false;
  std::uint64_t cycle_ = 0;
  std::uint64_t made_in_cycle_ = 0;
};

}  // namespace jointd::plugin
