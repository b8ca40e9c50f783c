#include "core/learning_supervisor.hpp"

#include <cmath>

namespace jointd::core {

LearningSupervisor::LearningSupervisor(std::vector<std::vector<ControllerInstance*>> learners,
                                       const SupervisorSettings& settings)
    : learners_(std::move(learners)),
      settings_(settings),
      joints_(learners_.size()),
      enabled_(new std::atomic<bool>[learners_.size()]),
      bypassed_(new std::atomic<bool>[learners_.size()]),
      frozen_(new std::atomic<bool>[learners_.size()]) {
  for (std::size_t j = 0; j < learners_.size(); ++j) {
    enabled_[j].store(true);
    bypassed_[j].store(false);
    frozen_[j].store(false);
  }
}

void LearningSupervisor::apply(std::size_t joint, void (*jointd_learner_ops::*op)(void*)) noexcept {
  for (ControllerInstance* learner : learners_[joint]) {
    (learner->learner()->*op)(learner->handle());
  }
}

void LearningSupervisor::motion_started() noexcept {
  cycles_since_start_ = 0;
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
                      (settings_.enabled && (s.guard_frozen || s.diverged));
  return frozen ? JOINTD_SIGNAL_LEARNING_FROZEN : 0u;
}

bool LearningSupervisor::guard(std::size_t joint, double error, double tilt) noexcept {
  if (!settings_.enabled || learners_[joint].empty()) return false;
  JointState& s = joints_[joint];
  if (std::abs(error) <= settings_.max_error && std::abs(tilt) <= settings_.max_tilt) {
    return s.guard_frozen;  // while frozen by the guard, the correction stays off
  }
  if (!s.guard_frozen) guard_trips_.fetch_add(1, std::memory_order_relaxed);
  s.guard_frozen = true;
  s.tripped_this_cycle = true;
  frozen_[joint].store(true, std::memory_order_relaxed);
  return true;
}

void LearningSupervisor::cycle_finished(const double* rms, std::size_t joints) noexcept {
  ++cycles_since_start_;
  if (!settings_.enabled) return;
  for (std::size_t j = 0; j < joints && j < joints_.size(); ++j) {
    if (learners_[j].empty()) continue;
    JointState& s = joints_[j];
    // A whole cycle inside the guard's range ends a guard freeze: the transient has passed.
    if (s.guard_frozen && !s.tripped_this_cycle) s.guard_frozen = false;
    s.tripped_this_cycle = false;
    frozen_[j].store(s.guard_frozen || s.diverged, std::memory_order_relaxed);
    const bool learned_this_cycle = cycles_since_start_ > settings_.warmup_cycles &&
                                    enabled_[j].load(std::memory_order_relaxed) &&
                                    !bypassed_[j].load(std::memory_order_relaxed);
    if (!learned_this_cycle || s.guard_frozen || s.diverged || !std::isfinite(rms[j])) continue;
    if (!s.have_best || rms[j] < s.best_rms) {
      apply(j, &jointd_learner_ops::checkpoint);
      checkpoints_.fetch_add(1, std::memory_order_relaxed);
      s.best_rms = rms[j];
      s.have_best = true;
      s.rises = 0;
      s.rollbacks_since_best = 0;
    } else if (rms[j] > settings_.rms_floor &&
               rms[j] > s.best_rms * (1.0 + settings_.rise_fraction)) {
      if (++s.rises >= settings_.rises_to_roll_back) {
        apply(j, &jointd_learner_ops::rollback);
        rollbacks_.fetch_add(1, std::memory_order_relaxed);
        s.rises = 0;
        if (++s.rollbacks_since_best >= settings_.rollbacks_to_freeze) {
          s.diverged = true;
          frozen_[j].store(true, std::memory_order_relaxed);
        }
      }
    } else {
      s.rises = 0;
    }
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
  return SupervisorCounters{checkpoints_.load(std::memory_order_relaxed),
                            rollbacks_.load(std::memory_order_relaxed),
                            guard_trips_.load(std::memory_order_relaxed)};
}

}  // namespace jointd::core
