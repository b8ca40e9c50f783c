// The gait's balance stabiliser (docs/balance.md, "The gait's stabiliser"): at every trajectory
// tick of a gait motion it moves the pelvis relative to the feet by a small shift that follows
// the measured ZMP's error against the plan's — the centre of mass goes where the measured ZMP
// says it is falling, so the ZMP comes back towards the plan (Choi et al. 2007's ZMP term) — and
// leaks back to the plan's posture; with a dcm_gain the shift also follows the error of the
// measured divergent component of motion (the centre of mass plus its velocity over the
// pendulum's frequency: Englsberger et al. 2015, Choi et al. 2007's CoM term) against the plan's,
// the centre of mass measured from the joints' angles and the body's attitude. The shift becomes
// joint angles through the legs' Jacobian the gait solved when it was loaded
// (motion::GaitMotion::shift): no solver runs here. In the stop's hold it also brings the joints
// with a hold integral (the gait's hold_integral_per_s: the ankles) to their set-points, and fades
// that correction out over a restart's lead-in (correct_hold): the restart from a stop walks
// (docs/motions.md, "Gait"). Built off the RT path; tick(), correct_hold() and change() are [RT].
#pragma once

#include <jointd/hal/backend.hpp>
#include <jointd/settings/fields.hpp>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>
#include <tuple>
#include <vector>

#include "balance/balance_estimator.hpp"
#include "motion/gait_motion.hpp"
#include "motion/motion.hpp"

namespace jointd::core {

struct StabiliserSettings {
  bool enabled = true;
  double zmp_gain = 4.0;    // 1/s
  double leak_s = 1.0;      // s
  double max_shift = 0.03;  // m
  double dcm_gain = 0.0;    // 1/s
  double velocity_cutoff_hz = 5.0;

  static constexpr auto fields() {
    using S = StabiliserSettings;
    return std::tuple{
        settings::flag("enabled", &S::enabled,
                       "correct a gait motion's posture from the measured ZMP (its feet's load "
                       "cells) against the planned"),
        settings::number("zmp_gain", &S::zmp_gain, -100, 100, "1/s",
                         "the pelvis's shift velocity per metre of ZMP error"),
        settings::number("leak_s", &S::leak_s, 0.01, 100, "s",
                         "the time constant with which the shift returns to the plan's posture"),
        settings::number("max_shift_mm", &S::max_shift, 0, 200, "mm",
                         "the largest shift of the pelvis either way, forward and sideways", 0.001),
        settings::number("dcm_gain", &S::dcm_gain, 0, 100, "1/s",
                         "the pelvis's shift velocity against the measured divergent component "
                         "of motion's error (the centre of mass from the joints' angles and the "
                         "body's attitude, plus its velocity over the pendulum's frequency), per "
                         "metre; 0: the ZMP term alone"),
        settings::number("velocity_cutoff_hz", &S::velocity_cutoff_hz, 0.1, 25, "Hz",
                         "the low-pass filter's cut-off on the measured centre of mass's velocity "
                         "(differenced at the trajectory rate)"),
    };
  }
};

struct StabiliserCounters {
  std::uint64_t corrected_ticks = 0;
  std::uint64_t saturated_ticks = 0;
  std::uint64_t dcm_ticks = 0;

  static constexpr auto fields() {
    using S = StabiliserCounters;
    return std::tuple{
        settings::counter("corrected_ticks", &S::corrected_ticks,
                          "trajectory ticks the stabiliser shifted a gait's posture"),
        settings::counter("saturated_ticks", &S::saturated_ticks,
                          "of those, ticks its shift was held at max_shift_mm"),
        settings::counter("dcm_ticks", &S::dcm_ticks,
                          "of those, ticks its divergent component of motion term acted (a "
                          "dcm_gain, the centre of mass measured, two feet)"),
    };
  }
};

class GaitStabiliser {
 public:
  // `motions` the trajectory's library; a gait among them is stabilised while it runs.
  GaitStabiliser(const motion::Trajectory& motions, const StabiliserSettings& settings,
                 std::size_t joints);

  // [RT] One trajectory tick of motion `current` at `setpoints`, its period `dt` s; `balance`
  // the tick's measurement (none: nullptr).
  void tick(std::size_t current, const motion::Setpoints& setpoints,
            const balance::BalanceSample* balance, double dt) noexcept;
  // [RT] After tick(): the stop's hold of a gait. For the hold's first restart_standing_s
  // (`held`: the sequencer holds its rest posture at `setpoints`) each joint with a hold integral
  // has its set-point moved by the integral of its error against `joints`' measurement — a
  // proportional loop stands off its set-point by its load, and the body with it — then the
  // correction is held. Once the hold ends it fades out along a smoothstep over the gait's
  // lead-in. `following`: the set-points follow the joints (a wait, a stream), it is dropped.
  void correct_hold(std::size_t current, const motion::Setpoints& setpoints,
                    std::span<const hal::JointState> joints, bool held, bool following,
                    double dt) noexcept;
  // [RT] Whether change() has anything to add this tick, and what, per joint (rad).
  bool active() const noexcept { return active_ || correcting_; }
  // Whether its DCM term reads the balance sample's centre of mass.
  bool uses_centre_of_mass() const noexcept { return settings_.enabled && settings_.dcm_gain > 0; }
  double change(std::size_t joint) const noexcept {
    return correcting_ ? change_[joint] + hold_share_ * hold_[joint] : change_[joint];
  }
  // [RT] The plan's balance at this tick while a gait walks (on or off), else nullptr.
  const motion::GaitPoint* plan() const noexcept { return walking_ ? &plan_ : nullptr; }
  // The last ZMP error (m, measured less planned) and shift.
  balance::Point error() const noexcept { return error_; }
  balance::Point shift() const noexcept { return shift_; }
  // The last divergent component of motion's error (m, measured less planned; 0 with dcm_gain 0).
  balance::Point dcm_error() const noexcept { return dcm_error_; }
  // [RT] The ticks it saturated since the last call and the largest shift asked for in them (m);
  // false, nothing changed, when none did. The loop turns them into one event a cycle.
  bool take_saturation(std::uint32_t& ticks, double& largest) noexcept;
  double limit() const noexcept { return settings_.max_shift; }
  // Any thread: the counts so far.
  StabiliserCounters counters() const noexcept {
    return {corrected_.load(std::memory_order_relaxed), saturated_.load(std::memory_order_relaxed),
            dcm_ticks_.load(std::memory_order_relaxed)};
  }

 private:
  StabiliserSettings settings_;
  std::vector<const motion::GaitMotion*> gaits_;  // per motion, nullptr if not a gait
  // [RT] The divergent component of motion's error into dcm_error_ from `balance`'s centre of
  // mass against `plan`'s; false while it cannot be told (no centre of mass, not two feet).
  bool estimate_dcm(const balance::BalanceSample& balance, const motion::GaitPoint& plan,
                    double pendulum_frequency, double dt) noexcept;
  void reset_dcm() noexcept;

  std::vector<double> change_;
  balance::Point error_, shift_, dcm_error_;
  // The CoM's error against each foot (left, right) at the last tick it was loaded, and the
  // error's filtered velocity.
  std::array<balance::Point, 2> com_error_{};
  std::array<bool, 2> com_error_known_{};
  balance::Point com_velocity_;
  bool com_velocity_known_ = false;
  std::uint32_t unreported_ticks_ = 0;  // saturated since take_saturation()
  double unreported_largest_ = 0;       // m
  motion::GaitPoint plan_;
  bool walking_ = false;
  bool active_ = false;
  // The stop's hold: the integral per joint, the gait it belongs to, the fade after the hold.
  std::vector<double> hold_;
  const motion::GaitMotion* hold_gait_ = nullptr;
  bool holding_ = false;
  double held_s_ = 0;  // since the hold began
  bool correcting_ = false;
  double hold_share_ = 1;
  double fading_s_ = 0;  // since the hold ended
  std::atomic<std::uint64_t> corrected_{0}, saturated_{0}, dcm_ticks_{0};
};

}  // namespace jointd::core
