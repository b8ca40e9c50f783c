#include "core/learning_supervisor.hpp"

#include <algorithm>
#include <cmath>

namespace jointd::core {

const char* kind_name(SupervisorEventKind kind) noexcept {
  switch (kind) {
    case SupervisorEventKind::kWarmupEnded:
      return "warmup_ended";
    case SupervisorEventKind::kRolledBack:
      return "rolled_back";
    case SupervisorEventKind::kRebaselined:
      return "rebaselined";
    case SupervisorEventKind::kFrozen:
      return "frozen";
    case SupervisorEventKind::kRelearning:
      return "relearning";
    case SupervisorEventKind::kGuardTrippedError:
      return "guard_tripped_error";
    case SupervisorEventKind::kGuardTrippedTilt:
      return "guard_tripped_tilt";
    case SupervisorEventKind::kGuardResumed:
      return "guard_resumed";
    case SupervisorEventKind::kBalanceHeld:
      return "balance_held";
    case SupervisorEventKind::kBalanceReleased:
      return "balance_released";
    case SupervisorEventKind::kBalanceSlowed:
      return "balance_slowed";
    case SupervisorEventKind::kSlowedDown:
      return "slowed_down";
    case SupervisorEventKind::kSpedUp:
      return "sped_up";
    case SupervisorEventKind::kStabiliserSaturated:
      return "stabiliser_saturated";
    case SupervisorEventKind::kDelayEstimated:
      return "delay_estimated";
    case SupervisorEventKind::kCount:
      break;
  }
  return "unknown";
}

LearningSupervisor::LearningSupervisor(std::vector<std::vector<ControllerInstance*>> learners,
                                       const SupervisorSettings& settings)
    : learners_(std::move(learners)),
      settings_(settings),
      joints_(learners_.size()),
      enabled_(new std::atomic<bool>[learners_.size()]),
      bypassed_(new std::atomic<bool>[learners_.size()]),
      frozen_(new std::atomic<bool>[learners_.size()]),
      events_(std::make_unique<rt::SpscRing<SupervisorEvent, 256>>()),
      delays_(new rt::Seqlock<JointDelayEstimate>[learners_.size()]),
      delay_counts_(learners_.size()) {
  for (std::size_t j = 0; j < learners_.size(); ++j) {
    delay_counts_[j].assign(learners_[j].size(), 0);
    enabled_[j].store(true);
    bypassed_[j].store(false);
    frozen_[j].store(false);
    any_learner_ = any_learner_ || !learners_[j].empty();
  }
}

void LearningSupervisor::tell(SupervisorEventKind kind, std::size_t joint, double value,
                              double reference, std::uint32_t count) noexcept {
  SupervisorEvent event = now_;
  event.joint = static_cast<std::uint32_t>(joint);
  event.kind = kind;
  event.count = count;
  event.value = value;
  event.reference = reference;
  publish(event);
}

void LearningSupervisor::publish(const SupervisorEvent& event) noexcept {
  // A full ring loses the line, never the decision or its count.
  if (!events_->try_push(event)) events_dropped_.fetch_add(1, std::memory_order_relaxed);
}

void LearningSupervisor::apply(std::size_t joint, void (*jointd_learner_ops::*op)(void*)) noexcept {
  for (ControllerInstance* learner : learners_[joint]) {
    (learner->learner()->*op)(learner->handle());
  }
}

void LearningSupervisor::motion_started() noexcept {
  cycles_since_start_ = 0;
  balance_held_ = balance_held_this_cycle_ = false;
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    JointState& s = joints_[j];
    s = JointState{};
    frozen_[j].store(false, std::memory_order_relaxed);
  }
}

std::uint32_t LearningSupervisor::flags(std::size_t joint) const noexcept {
  const JointState& s = joints_[joint];
  const bool warming_up = settings_.enabled && cycles_since_start_ < settings_.warmup_cycles;
  const bool frozen = !enabled_[joint].load(std::memory_order_relaxed) ||
                      bypassed_[joint].load(std::memory_order_relaxed) || warming_up ||
                      (settings_.enabled && (s.guard_frozen || s.diverged || s.on_trial)) ||
                      balance_held_;
  if (frozen) return JOINTD_SIGNAL_LEARNING_FROZEN;
  return settings_.enabled ? s.slowdown << JOINTD_SIGNAL_SLOWDOWN_SHIFT : 0u;
}

bool LearningSupervisor::guard(std::size_t joint, double error, double tilt) noexcept {
  if (!settings_.enabled || learners_[joint].empty()) return false;
  JointState& s = joints_[joint];
  if (std::abs(error) <= settings_.max_error && std::abs(tilt) <= settings_.max_tilt) {
    return s.guard_frozen;  // while frozen by the guard, the correction stays off
  }
  if (!s.guard_frozen) {
    guard_trips_.fetch_add(1, std::memory_order_relaxed);
    if (std::abs(error) > settings_.max_error) {
      tell(SupervisorEventKind::kGuardTrippedError, joint, std::abs(error), settings_.max_error);
    } else {
      tell(SupervisorEventKind::kGuardTrippedTilt, joint, std::abs(tilt), settings_.max_tilt);
    }
  }
  s.guard_frozen = true;
  s.tripped_this_cycle = true;
  frozen_[joint].store(true, std::memory_order_relaxed);
  return true;
}

void LearningSupervisor::new_best(std::size_t joint, double rms) noexcept {
  JointState& s = joints_[joint];
  apply(joint, &jointd_learner_ops::checkpoint);
  checkpoints_.fetch_add(1, std::memory_order_relaxed);
  s.best_rms = rms;
  s.have_best = true;
  s.rises = 0;
  s.rollbacks_since_best = 0;
}

void LearningSupervisor::rebaseline(std::size_t joint, double rms) noexcept {
  rebaselines_.fetch_add(1, std::memory_order_relaxed);
  new_best(joint, rms);
}

bool LearningSupervisor::is_rise(const JointState& s, double rms) const noexcept {
  return rms > settings_.rms_floor && rms > s.best_rms * (1.0 + settings_.rise_fraction);
}

void LearningSupervisor::roll_back(std::size_t joint, double rms) noexcept {
  JointState& s = joints_[joint];
  apply(joint, &jointd_learner_ops::rollback);
  rollbacks_.fetch_add(1, std::memory_order_relaxed);
  s.rises = 0;
  s.on_trial = true;
  ++s.rollbacks_since_best;
  tell(SupervisorEventKind::kRolledBack, joint, rms, s.best_rms, s.rollbacks_since_best);
}

// The restored best table has run a cycle unlearned. Not even half-way back from the first rise
// to the best: the plant changed under the table, whose level is the new best. Back nearer the
// best: the learner diverged, and repeated divergence freezes the joint.
void LearningSupervisor::judge_trial(std::size_t joint, double rms) noexcept {
  JointState& s = joints_[joint];
  s.on_trial = false;
  if (is_rise(s, rms) && rms > 0.5 * (s.best_rms + s.first_rise_rms)) {
    tell(SupervisorEventKind::kRebaselined, joint, rms, s.best_rms, s.rollbacks_since_best);
    rebaseline(joint, rms);
  } else if (s.rollbacks_since_best >= settings_.rollbacks_to_freeze) {
    s.diverged = true;
    s.rises = 0;
    tell(SupervisorEventKind::kFrozen, joint, rms, s.best_rms, s.rollbacks_since_best);
  }
}

// With the slow-down, the tables learning starts from are a checkpoint too: a balance hold in the
// first learning cycle, before any best, returns to them rather than keep what that cycle learned.
void LearningSupervisor::keep_start() noexcept {
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (learners_[j].empty()) continue;
    apply(j, &jointd_learner_ops::checkpoint);
    joints_[j].have_start = true;
  }
}

bool LearningSupervisor::slow_down(std::size_t joint) noexcept {
  JointState& s = joints_[joint];
  s.calm_cycles = 0;
  if (!settings_.enabled || s.slowdown >= settings_.max_slowdown) return false;
  ++s.slowdown;
  slowdowns_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

void LearningSupervisor::slow_to_the_slowest(std::size_t joint) noexcept {
  while (slow_down(joint)) {
  }
}

// A rise is not calm (with slow_on_rise it halves the joint's rate); restore_cycles calm cycles
// in a row give one halving back.
void LearningSupervisor::judge_speed(std::size_t joint, bool rise, double rms) noexcept {
  if (settings_.max_slowdown == 0) return;
  JointState& s = joints_[joint];
  if (rise) {
    s.calm_cycles = 0;
    if (settings_.slow_on_rise && slow_down(joint))
      tell(SupervisorEventKind::kSlowedDown, joint, rms, s.best_rms, s.slowdown);
  } else if (++s.calm_cycles >= settings_.restore_cycles && s.slowdown > 0) {
    --s.slowdown;
    s.calm_cycles = 0;
    tell(SupervisorEventKind::kSpedUp, joint, rms, s.best_rms, s.slowdown);
  }
}

// A shrink is not calm either (with slow_on_shrink it halves every learning joint's rate).
void LearningSupervisor::slow_down_all(double margin, double reference) noexcept {
  std::uint32_t largest = 0;
  bool slowed = false;
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (learners_[j].empty()) continue;
    joints_[j].calm_cycles = 0;
    if (!settings_.slow_on_shrink) continue;
    slowed = slow_down(j) || slowed;
    largest = std::max(largest, joints_[j].slowdown);
  }
  if (slowed) tell(SupervisorEventKind::kBalanceSlowed, kAllJoints, margin, reference, largest);
}

void LearningSupervisor::judge_cycle(std::size_t joint, double rms) noexcept {
  JointState& s = joints_[joint];
  const bool rise = is_rise(s, rms);
  if (s.have_best && !s.diverged && !s.on_trial) judge_speed(joint, rise, rms);
  if (s.diverged) {
    // Frozen on its best table, which no longer holds the error down: the plant has changed (a
    // load), so the joint learns again from the new level.
    s.rises = rise ? s.rises + 1 : 0;
    if (s.rises >= settings_.rises_to_roll_back) {
      tell(SupervisorEventKind::kRelearning, joint, rms, s.best_rms, s.rises);
      s.diverged = false;
      rebaseline(joint, rms);
    }
  } else if (s.on_trial) {
    judge_trial(joint, rms);
  } else if (!s.have_best || rms < s.best_rms) {
    new_best(joint, rms);
  } else if (rise) {
    if (s.rises == 0) s.first_rise_rms = rms;
    if (++s.rises >= settings_.rises_to_roll_back) roll_back(joint, rms);
  } else {
    s.rises = 0;
  }
}

void LearningSupervisor::hold_for_balance(double margin, double reference,
                                          std::uint32_t holds) noexcept {
  balance_held_ = balance_held_this_cycle_ = true;
  tell(SupervisorEventKind::kBalanceHeld, kAllJoints, margin, reference, holds);
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    if (learners_[j].empty()) continue;
    JointState& s = joints_[j];
    if (s.have_best || s.have_start) apply(j, &jointd_learner_ops::rollback);
    slow_to_the_slowest(j);  // released, it earns its rate back cycle by cycle
    s.rises = 0;
    s.on_trial = false;
    frozen_[j].store(true, std::memory_order_relaxed);
  }
}

void LearningSupervisor::release_balance_hold(double margin, std::uint32_t clean_cycles) noexcept {
  balance_held_ = false;
  tell(SupervisorEventKind::kBalanceReleased, kAllJoints, margin, 0, clean_cycles);
}

// Every learner that measures a delay reports a new one by a new count: the last is published and
// told. Polled at a cycle's end, when a measurement's window closes (at a cycle's first tick, so
// it is read at the end of that cycle); O(learners), one indirect call each.
void LearningSupervisor::read_delay_estimates() noexcept {
  for (std::size_t j = 0; j < learners_.size(); ++j) {
    for (std::size_t k = 0; k < learners_[j].size(); ++k) {
      const ControllerInstance& learner = *learners_[j][k];
      const auto read = learner.learner()->delay_estimate;
      jointd_delay_estimate e{};
      if (read == nullptr || read(learner.handle(), &e) != 0 || e.count == delay_counts_[j][k]) {
        continue;
      }
      delay_counts_[j][k] = e.count;
      delays_[j].store(JointDelayEstimate{true, e.delay_ticks, e.confidence, e.samples, e.count,
                                          e.cycle, now_.time});
      SupervisorEvent told = now_;
      told.cycle = e.cycle;
      told.joint = static_cast<std::uint32_t>(j);
      told.kind = SupervisorEventKind::kDelayEstimated;
      told.count = e.count;
      told.value = e.delay_ticks;
      told.reference = e.confidence;
      publish(told);
    }
  }
}

JointDelayEstimate LearningSupervisor::delay_estimate(std::size_t joint) const noexcept {
  return delays_[joint].load();
}

void LearningSupervisor::cycle_finished(const double* rms, std::size_t joints) noexcept {
  read_delay_estimates();
  ++cycles_since_start_;
  // A cycle the balance guard held (in part) ran on restored tables: it says nothing of learning.
  const bool balance_held = balance_held_this_cycle_;
  balance_held_this_cycle_ = balance_held_;
  if (!settings_.enabled) return;
  if (any_learner_ && cycles_since_start_ == settings_.warmup_cycles) {
    tell(SupervisorEventKind::kWarmupEnded, kAllJoints, 0, 0, settings_.warmup_cycles);
    if (settings_.max_slowdown > 0) keep_start();
  }
  for (std::size_t j = 0; j < joints && j < joints_.size(); ++j) {
    if (learners_[j].empty()) continue;
    JointState& s = joints_[j];
    // A cycle that ran with the correction zeroed by the guard says nothing about the table.
    const bool guarded = s.guard_frozen || s.tripped_this_cycle || balance_held;
    // A whole cycle inside the guard's range ends a guard freeze: the transient has passed.
    if (s.guard_frozen && !s.tripped_this_cycle) {
      s.guard_frozen = false;
      tell(SupervisorEventKind::kGuardResumed, j, rms[j], 0);
    }
    s.tripped_this_cycle = false;
    const bool learned_this_cycle = cycles_since_start_ > settings_.warmup_cycles &&
                                    enabled_[j].load(std::memory_order_relaxed) &&
                                    !bypassed_[j].load(std::memory_order_relaxed);
    if (learned_this_cycle && !guarded && std::isfinite(rms[j])) {
      judge_cycle(j, rms[j]);
    }
    frozen_[j].store(s.guard_frozen || s.diverged || s.on_trial || balance_held_,
                     std::memory_order_relaxed);
  }
}

void LearningSupervisor::set_enabled(std::size_t joint, bool enabled) noexcept {
  enabled_[joint].store(enabled, std::memory_order_relaxed);
}

bool LearningSupervisor::enabled(std::size_t joint) const noexcept {
  return enabled_[joint].load(std::memory_order_relaxed);
}

void LearningSupervisor::set_bypassed(std::size_t joint, bool bypassed) noexcept {
  bypassed_[joint].store(bypassed, std::memory_order_relaxed);
}

bool LearningSupervisor::bypassed(std::size_t joint) const noexcept {
  return bypassed_[joint].load(std::memory_order_relaxed);
}

bool LearningSupervisor::frozen(std::size_t joint) const noexcept {
  return frozen_[joint].load(std::memory_order_relaxed);
}

SupervisorCounters LearningSupervisor::counters() const noexcept {
  return SupervisorCounters{
      checkpoints_.load(std::memory_order_relaxed),    rollbacks_.load(std::memory_order_relaxed),
      guard_trips_.load(std::memory_order_relaxed),    rebaselines_.load(std::memory_order_relaxed),
      events_dropped_.load(std::memory_order_relaxed), slowdowns_.load(std::memory_order_relaxed)};
}

}  // namespace jointd::core
