#include "core/balance_guard.hpp"

#include <algorithm>

namespace jointd::core {

void BalanceGuard::motion_started() noexcept {
  have_reference_ = have_last_ = have_tick_ = slowed_in_fall_ = false;
  cycles_ = shrinks_ = clean_cycles_ = falling_ = holds_ = 0;
}

bool BalanceGuard::shrunk(double margin) const noexcept {
  return have_reference_ && margin < reference_ * (1.0 - settings_.shrink_fraction);
}

bool BalanceGuard::guarding() const noexcept {
  return have_reference_ && reference_ >= settings_.min_reference && cycles_ >= warmup_cycles_ &&
         !supervisor_.balance_held();
}

void BalanceGuard::hold(std::atomic<std::uint64_t>& counter, double margin,
                        double reference) noexcept {
  counter.fetch_add(1, std::memory_order_relaxed);
  ++holds_;
  supervisor_.hold_for_balance(margin, reference, holds_);
  shrinks_ = clean_cycles_ = falling_ = 0;
}

void BalanceGuard::tick(const balance::BalanceSample& sample, double dt) noexcept {
  if (!settings_.enabled || !sample.valid) {
    have_tick_ = false;
    return;
  }
  const double margin = sample.margin;
  const double falling = have_tick_ && dt > 0 ? (tick_margin_ - margin) / dt : 0;  // m/s
  falling_ = falling > 0 ? falling_ + 1 : 0;
  if (falling_ == 0) slowed_in_fall_ = false;
  if (guarding() && settings_.horizon_s > 0 && falling_ >= settings_.falling_ticks &&
      margin < settings_.hold_margin && margin < falling * settings_.horizon_s) {
    hold(fall_holds_, margin, settings_.hold_margin);
  } else if (guarding() && falling_ >= settings_.falling_ticks && shrunk(margin) &&
             !slowed_in_fall_) {
    // Falling below the shrunk level, still short of a hold: slower learners, once a fall.
    supervisor_.slow_down_all(margin, reference_ * (1.0 - settings_.shrink_fraction));
    slowed_in_fall_ = true;
  }
  tick_margin_ = margin;
  have_tick_ = true;
}

void BalanceGuard::cycle_finished(const CycleBalance& balance) noexcept {
  const bool learned = guarding();
  ++cycles_;
  if (!settings_.enabled || balance.measured_s <= 0) return;
  const double margin = balance.stance_min_margin;  // a gait: its single supports only
  if (supervisor_.balance_held()) {
    clean_cycles_ = shrunk(margin) ? 0 : clean_cycles_ + 1;
    if (clean_cycles_ >= settings_.release_cycles && holds_ < settings_.holds_to_freeze) {
      supervisor_.release_balance_hold(margin, clean_cycles_);
      releases_.fetch_add(1, std::memory_order_relaxed);
      clean_cycles_ = 0;
    }
  } else if (learned && have_last_) {
    shrinks_ = margin < last_margin_ - settings_.shrink_step ? shrinks_ + 1 : 0;
    const double level = reference_ * (1.0 - settings_.shrink_fraction);
    if (shrinks_ >= settings_.shrinks_to_hold && shrunk(margin)) {
      hold(trend_holds_, margin, level);
    } else if (shrinks_ > 0 && shrunk(margin)) {
      supervisor_.slow_down_all(margin, level);  // a shrink short of a hold: slower learners
    }
  }
  if (!have_reference_ || margin > reference_) reference_ = margin;
  have_reference_ = true;
  last_margin_ = margin;
  have_last_ = true;
}

BalanceGuardCounters BalanceGuard::counters() const noexcept {
  return BalanceGuardCounters{trend_holds_.load(std::memory_order_relaxed),
                              fall_holds_.load(std::memory_order_relaxed),
                              releases_.load(std::memory_order_relaxed)};
}

}  // namespace jointd::core
