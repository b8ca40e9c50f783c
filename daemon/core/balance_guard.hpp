// The learning supervisor's balance guard: sees a fall coming from the trend of the centre of
// pressure's margin to the support polygon's edge (core/cycle_statistics, balance/), not from a
// fixed tilt, and holds every learner (LearningSupervisor::hold_for_balance: the tables back to
// their best, learning frozen) before the robot goes over.
//
// - The reference is the best balance seen since the motion started: the largest smallest-margin
//   of a cycle. Below `min_reference` the guard has nothing to guard (a motion whose every cycle
//   touches the edge, as stepping does when the stance foot rolls onto its toes) and stays idle.
// - Cycle over cycle: when a cycle's smallest margin has shrunk `shrinks_to_hold` cycles in a row,
//   each by more than `shrink_step` below the last, and ends more than `shrink_fraction` of the
//   reference below it, the learners are held.
// - Within a cycle: when the margin has fallen for `falling_ticks` trajectory ticks in a row, is
//   below `hold_margin` and at its rate would reach the edge within `horizon_s`, they are held at
//   once (the fall is under way; a load or a push that leaves more margin is left to the cycle
//   rule and the supervisor).
// - Short of a hold, a cycle whose smallest margin shrank below the shrunk level, or a margin
//   falling below it for `falling_ticks` ticks (once a fall), slows every learner down
//   (LearningSupervisor::slow_down_all, with its max_slowdown above 0 and slow_on_shrink).
// - A hold is released after `release_cycles` cycles whose smallest margin is back within
//   `shrink_fraction` of the reference; the `holds_to_freeze`-th hold since the motion started is
//   never released (the learner diverges again each time it is let go).
//
// The cycles of the warm-up (no learning) count for the reference; the guard acts only in cycles
// that learn. Everything after construction is [RT].
#pragma once

#include <atomic>
#include <cstdint>
#include <tuple>

#include <jointd/settings/fields.hpp>

#include "balance/balance_estimator.hpp"
#include "core/cycle_statistics.hpp"
#include "core/learning_supervisor.hpp"

namespace jointd::core {

struct BalanceGuardSettings {
  bool enabled = true;
  double min_reference = 0.03;  // m
  double shrink_fraction = 0.2;
  double shrink_step = 0.001;  // m
  std::uint32_t shrinks_to_hold = 2;
  double hold_margin = 0.02;  // m
  double horizon_s = 0.5;
  std::uint32_t falling_ticks = 3;
  std::uint32_t release_cycles = 2;
  std::uint32_t holds_to_freeze = 2;

  static constexpr auto fields() {
    using S = BalanceGuardSettings;
    return std::tuple{
        settings::flag("enabled", &S::enabled,
                       "hold the learners when the balance margin's trend points to a fall"),
        settings::number("min_reference_mm", &S::min_reference, 0, 1000, "mm",
                         "the guard acts only when the best cycle's smallest margin is at least "
                         "this (stepping touches the edge every cycle)",
                         0.001),
        settings::number("shrink_fraction", &S::shrink_fraction, 0, 1, "",
                         "a margin this fraction of the reference below it is shrunk"),
        settings::number("shrink_step_mm", &S::shrink_step, 0, 1000, "mm",
                         "a cycle's smallest margin this much below the last cycle's is a shrink",
                         0.001),
        settings::number("shrinks_to_hold", &S::shrinks_to_hold, 1, 100, "cycles",
                         "shrinks in a row that hold the learners"),
        settings::number("hold_margin_mm", &S::hold_margin, 0, 1000, "mm",
                         "within a cycle: a margin below this, falling to the edge within "
                         "horizon_s, holds them at once",
                         0.001),
        settings::number("horizon_s", &S::horizon_s, 0, 60, "s",
                         "within a cycle: how soon the falling margin would reach the edge; 0 = "
                         "never hold within a cycle"),
        settings::number(
            "falling_ticks", &S::falling_ticks, 1, 1000, "ticks",
            "trajectory ticks in a row the margin must fall for the within-cycle hold"),
        settings::number("release_cycles", &S::release_cycles, 1, 1000, "cycles",
                         "cycles back near the reference that release a hold"),
        settings::number("holds_to_freeze", &S::holds_to_freeze, 1, 1000, "",
                         "holds since the motion started after which the learners stay held"),
    };
  }
};

struct BalanceGuardCounters {
  std::uint64_t trend_holds = 0;
  std::uint64_t fall_holds = 0;
  std::uint64_t releases = 0;

  static constexpr auto fields() {
    using C = BalanceGuardCounters;
    return std::tuple{
        settings::counter("balance_trend_holds", &C::trend_holds,
                          "learners held because the cycles' smallest margin kept shrinking"),
        settings::counter("balance_fall_holds", &C::fall_holds,
                          "learners held because the margin fell towards the edge within a cycle"),
        settings::counter("balance_releases", &C::releases,
                          "holds released after the margin came back"),
    };
  }
};

class BalanceGuard {
 public:
  // `warmup_cycles`: the supervisor's, whose cycles do not learn.
  BalanceGuard(LearningSupervisor& supervisor, const BalanceGuardSettings& settings,
               std::uint32_t warmup_cycles) noexcept
      : supervisor_(supervisor), settings_(settings), warmup_cycles_(warmup_cycles) {}

  // [RT] The motion (re)started: the reference is found again.
  void motion_started() noexcept;
  // [RT] A trajectory tick of a cycle, `dt` s after the last, with the balance of its last
  // joint-loop tick.
  void tick(const balance::BalanceSample& sample, double dt) noexcept;
  // [RT] A cycle ended with this balance. Call before the supervisor's cycle_finished, so a held
  // cycle is not judged.
  void cycle_finished(const CycleBalance& balance) noexcept;
  // Any thread.
  BalanceGuardCounters counters() const noexcept;

 private:
  // Holds the learners (counted in `counter`): `margin` fell below `reference` (m).
  void hold(std::atomic<std::uint64_t>& counter, double margin, double reference) noexcept;
  bool shrunk(double margin) const noexcept;
  bool guarding() const noexcept;

  LearningSupervisor& supervisor_;
  BalanceGuardSettings settings_;
  std::uint32_t warmup_cycles_;
  std::uint32_t cycles_ = 0;  // since the motion started
  bool have_reference_ = false;
  double reference_ = 0;    // m
  double last_margin_ = 0;  // m, the last cycle's smallest margin
  bool have_last_ = false;
  std::uint32_t shrinks_ = 0;
  std::uint32_t clean_cycles_ = 0;
  std::uint32_t holds_ = 0;  // since the motion started
  bool have_tick_ = false;
  double tick_margin_ = 0;       // m, at the last trajectory tick
  std::uint32_t falling_ = 0;    // trajectory ticks in a row
  bool slowed_in_fall_ = false;  // this fall has slowed the learners (slow_down_all) once
  std::atomic<std::uint64_t> trend_holds_{0};
  std::atomic<std::uint64_t> fall_holds_{0};
  std::atomic<std::uint64_t> releases_{0};
};

}  // namespace jointd::core
