// Guards every learning controller (FAM, ILC) the same way, from the daemon's side of the ABI:
//
// - no learning in the first `warmup_cycles` cycles after the motion (re)starts: the error of a
//   transition is not the error of the cycle to learn;
// - with `max_slowdown` > 0, the slow-down: a balance hold (below) sends every learning joint to
//   2^-max_slowdown of its rate, and `restore_cycles` calm cycles in a row (no rise, no shrinking
//   margin) give a joint back one halving; so a learner that overbalances the robot learns on,
//   slower, after the hold rather than being held for good at the next. Two earlier triggers are
//   opt-in, as they also slow the default learners (docs/results.md, 11): `slow_on_rise`, a
//   joint's cycle RMS rising above its best (a rise, as below) halves its rate (the default
//   learners' coupled joints rise while the knee learns, and stepping's errors rise cycle to
//   cycle); `slow_on_shrink`, the balance guard seeing the margin shrink short of a hold halves
//   every joint's (slow_down_all; the 5 kg load's transient shrinks it too). The roll-back and
//   the freeze below stay the last resort;
// - per cycle: the best table so far is checkpointed; when a joint's cycle RMS is
//   `rises_to_roll_back` cycles in a row more than `rise_fraction` (and above `rms_floor`,
//   where noise dominates) above the best, its table is rolled back to that best — freezing would
//   keep a bad table. The cycle after a roll-back is a trial of the restored table, learning
//   paused: if it does not come at least half-way back from the first rise to the best, the plant
//   has changed (a load, a coupled joint's new table), not the learner, and its level becomes the
//   new best to learn down from — so a stale best never locks a joint; otherwise the learner was
//   at fault, and after `rollbacks_to_freeze` such roll-backs without a new best the joint is
//   frozen on its best table — until that table's error rises as a rise would (a load changed
//   the plant), when it learns again from the new level;
// - per tick: when a joint's |error| leaves `max_error`, or the body tilts past `max_tilt`, the
//   correction is zeroed and learning frozen at once (a fall takes 2-3 cycles; a per-cycle guard
//   is too slow). Learning resumes once a whole cycle has stayed inside the range again, so a
//   changed load (a 5 kg payload) is relearned;
// - the balance guard (core/balance_guard) may hold every learner at once: each joint's table back
//   to its best, learning frozen, until the guard releases it (hold_for_balance);
// - learning can be switched off per joint at runtime (set_enabled), from any thread, and a
//   joint's learned correction taken out of its command altogether (set_bypassed): the joint runs
//   on its velocity loop alone and, its output unused, does not learn either.
//
// Every decision but a routine new best (counted, not told) is an event for the main thread (a
// ring: the RT thread does not log), which logs it and publishes it on /jointd/supervisor.
//
// Everything is [RT] except construction; the calls marked "Any thread" are lock-free.
#pragma once

#include <atomic>
#include <cstdint>
#include <limits>
#include <memory>
#include <tuple>
#include <vector>

#include <jointd/rt/seqlock.hpp>
#include <jointd/rt/spsc_ring.hpp>
#include <jointd/settings/fields.hpp>

#include "core/controller_instance.hpp"

namespace jointd::core {

struct SupervisorSettings {
  bool enabled = true;
  std::uint32_t warmup_cycles = 1;
  double rise_fraction = 0.05;
  std::uint32_t rises_to_roll_back = 2;
  std::uint32_t rollbacks_to_freeze = 3;
  double rms_floor = 0.00087266;   // rad (0.05 deg)
  double max_error = 0.17453293;   // rad (10 deg)
  double max_tilt = 0.26179939;    // rad (15 deg)
  std::uint32_t max_slowdown = 0;  // halvings of a learner's rate; 0: never slowed
  std::uint32_t restore_cycles = 3;
  bool slow_on_rise = false;
  bool slow_on_shrink = false;

  static constexpr auto fields() {
    using S = SupervisorSettings;
    constexpr double deg = settings::kRadiansPerDegree;
    return std::tuple{
        settings::flag("enabled", &S::enabled, "guard every learning stage"),
        settings::number("warmup_cycles", &S::warmup_cycles, 0, 100, "cycles",
                         "no learning in these first cycles after the motion (re)starts"),
        settings::number("rise_fraction", &S::rise_fraction, 0, 10, "",
                         "a cycle RMS this fraction above the best is a rise"),
        settings::number("rises_to_roll_back", &S::rises_to_roll_back, 1, 100, "cycles",
                         "rises in a row that roll the table back to its best"),
        settings::number("rollbacks_to_freeze", &S::rollbacks_to_freeze, 1, 1000, "",
                         "roll-backs without a new best that freeze the joint on its best table"),
        settings::number("rms_floor_deg", &S::rms_floor, 0, 90, "deg",
                         "below this cycle RMS noise dominates: no rise is judged", deg),
        settings::number("max_error_deg", &S::max_error, 0.01, 180, "deg",
                         "a larger |error| zeroes the correction and freezes learning at once",
                         deg),
        settings::number("max_tilt_deg", &S::max_tilt, 0.01, 90, "deg",
                         "a larger body roll or pitch does the same", deg),
        settings::number("max_slowdown", &S::max_slowdown, 0, 15, "halvings",
                         "a balance hold sends every learning joint to this many halvings of its "
                         "learning rate (0 = never slowed: held, rolled back, frozen)"),
        settings::number("restore_cycles", &S::restore_cycles, 1, 1000, "cycles",
                         "cycles in a row without a rise or a shrinking margin that give a "
                         "slowed joint back one halving"),
        settings::flag("slow_on_rise", &S::slow_on_rise,
                       "a joint's rise halves its learning rate too (it also slows the default "
                       "learners' coupled joints and stepping)"),
        settings::flag("slow_on_shrink", &S::slow_on_shrink,
                       "the balance margin shrinking short of a hold halves every learning "
                       "joint's rate too (a load's transient shrinks it as well)"),
    };
  }
};

struct SupervisorCounters {
  std::uint64_t checkpoints = 0;
  std::uint64_t rollbacks = 0;
  std::uint64_t guard_trips = 0;
  std::uint64_t rebaselines = 0;
  std::uint64_t events_dropped = 0;
  std::uint64_t slowdowns = 0;

  static constexpr auto fields() {
    using C = SupervisorCounters;
    return std::tuple{
        settings::counter("slowdowns", &C::slowdowns,
                          "halvings of a joint's learning rate (a rise, a shrinking margin)"),
        settings::counter("checkpoints", &C::checkpoints, "new best tables kept"),
        settings::counter("rollbacks", &C::rollbacks, "tables rolled back to their best"),
        settings::counter("rebaselines", &C::rebaselines,
                          "trials after a roll-back that found the plant changed, not the learner"),
        settings::counter("guard_trips", &C::guard_trips,
                          "ticks a joint's error or the body's tilt left its range"),
        settings::counter("events_dropped", &C::events_dropped,
                          "decisions not told to the log and /jointd/supervisor because the "
                          "ring to the main thread was full (counted above all the same)"),
    };
  }
};

// What the supervisor decided, with what its event's value, reference and count hold (rad). A new
// kind goes before kCount and gets its name in kind_name().
enum class SupervisorEventKind : std::uint8_t {
  kWarmupEnded,        // the warm-up is over, learning starts (all joints); count: its cycles
  kRolledBack,         // value: the cycle's RMS, reference: the best's; count: roll-backs since
  kRebaselined,        // the trial after a roll-back found the plant changed: value (the trial's
                       // RMS) is the new best, reference the old one; count: roll-backs since
  kFrozen,             // frozen on the best table: value the trial's RMS, reference the best's,
                       // count: roll-backs without a new best
  kRelearning,         // a frozen joint's RMS (value) rose above the best's (reference) `count`
                       // cycles in a row: it learns again from the new level
  kGuardTrippedError,  // value: |error|, reference: max_error; correction zeroed, learning frozen
  kGuardTrippedTilt,   // value: the tilt, reference: max_tilt; the same
  kGuardResumed,       // a whole cycle inside the guard's range: learns again; value its RMS
  // The balance guard (core/balance_guard), all joints; value and reference in m, not rad:
  kBalanceHeld,      // tables rolled back, learning held: value the margin that set it off,
                     // reference the level it fell below; count: holds since the motion started
  kBalanceReleased,  // learning again: value the last clean cycle's smallest margin; count: the
                     // clean cycles
  kBalanceSlowed,    // every learning joint halved: value the margin, reference the level it fell
                     // below; count: the largest slow-down now
  // The slow-down (max_slowdown > 0), one joint; count: its halvings now:
  kSlowedDown,  // value: the cycle's RMS, reference: the best's
  kSpedUp,      // value: the cycle's RMS; restore_cycles calm cycles gave back one halving
  // The gait's stabiliser (core/gait_stabiliser), all joints, at most one a cycle: its shift was
  // held at its limit; value the largest shift it asked for (m), reference the limit (m), count
  // the saturated trajectory ticks since the last.
  kStabiliserSaturated,
  // A learner measured its actuator delay (jointd_learner_ops::delay_estimate), one joint: value
  // the delay in trajectory ticks, reference the confidence (-1..1), count its estimates so far;
  // the event's cycle is the one whose start closed the measurement.
  kDelayEstimated,
  kCount
};
// "rolled_back", "guard_tripped_error", ...: the event's kind in JSON and the log.
const char* kind_name(SupervisorEventKind kind) noexcept;
// The balance guard's and the stabiliser's kinds, whose figures are lengths (m), not angles.
constexpr bool is_balance_event(SupervisorEventKind kind) noexcept {
  return kind == SupervisorEventKind::kBalanceHeld ||
         kind == SupervisorEventKind::kStabiliserSaturated ||
         kind == SupervisorEventKind::kBalanceReleased ||
         kind == SupervisorEventKind::kBalanceSlowed;
}

// A figure in trajectory ticks and a correlation, neither an angle nor a length.
constexpr bool is_delay_event(SupervisorEventKind kind) noexcept {
  return kind == SupervisorEventKind::kDelayEstimated;
}

inline constexpr std::uint32_t kAllJoints = ~std::uint32_t{0};

// A joint's last measured actuator delay, as the supervisor last read it from its learner.
struct JointDelayEstimate {
  bool valid = false;  // a learner of the joint has measured one
  std::uint32_t delay_ticks = 0;
  double confidence = 0;
  std::uint32_t samples = 0;
  std::uint32_t estimates = 0;
  std::uint64_t cycle = 0;  // its window closed at this motion cycle's start
  double time = 0;          // s, when the supervisor read it (that cycle's end)

  static constexpr auto fields() {
    using D = JointDelayEstimate;
    constexpr double inf = std::numeric_limits<double>::infinity();
    return std::tuple{
        settings::number("delay_ticks", &D::delay_ticks, 0, 1000, "ticks",
                         "the measured actuator delay, in trajectory ticks"),
        settings::number("confidence", &D::confidence, -1, 1, "",
                         "the normalised correlation of the command's and the response's changes "
                         "at that delay"),
        settings::number("samples", &D::samples, 0, 1e9, "ticks", "ticks it was measured over"),
        settings::number("estimates", &D::estimates, 0, 1e9, "",
                         "delays this joint's learner has measured"),
        settings::number("cycle", &D::cycle, 0, 1e18, "",
                         "the motion cycle whose start closed the measurement"),
        settings::number("time_s", &D::time, 0, inf, "s",
                         "when the supervisor read it (the end of that cycle)"),
    };
  }
};

// One decision: when (the loop's time and tick, the motion cycle it concerns), which joint
// (kAllJoints for all), and the figures behind it (rad; what they are depends on the kind).
struct SupervisorEvent {
  double time = 0;
  std::uint64_t tick = 0;
  std::uint64_t cycle = 0;
  std::uint32_t joint = kAllJoints;
  SupervisorEventKind kind = SupervisorEventKind::kWarmupEnded;
  std::uint32_t count = 0;
  double value = 0;
  double reference = 0;
};

class LearningSupervisor {
 public:
  // One entry per joint: that joint's learning stages (may be empty).
  LearningSupervisor(std::vector<std::vector<ControllerInstance*>> learners,
                     const SupervisorSettings& settings);

  // [RT] The loop's time and tick and the motion cycle the next events belong to.
  void stamp(double time, std::uint64_t tick, std::uint64_t cycle) noexcept {
    now_ = SupervisorEvent{time, tick, cycle};
  }
  // [RT] Start of a motion (or a restart after a stop): warm-up again, guards cleared.
  void motion_started() noexcept;
  // [RT] Before the learning stages of `joint` run: JOINTD_SIGNAL_LEARNING_FROZEN or 0.
  std::uint32_t flags(std::size_t joint) const noexcept;
  // [RT] After they ran: trips the guard on a large error or tilt; true if the correction must
  // be zeroed this tick.
  bool guard(std::size_t joint, double error, double tilt) noexcept;
  // [RT] A cycle ended with these per-joint RMS errors (rad). Also reads the learners' new delay
  // estimates (an event each), whether or not the supervisor is enabled.
  void cycle_finished(const double* rms, std::size_t joints) noexcept;
  // [RT] The balance guard's hold: every learning joint's table rolled back to its best (where it
  // has one) and learning frozen, until release_balance_hold(). Held cycles are not judged.
  // `margin` and `reference` (m) and `count` go into the event (kBalanceHeld, kBalanceReleased).
  void hold_for_balance(double margin, double reference, std::uint32_t holds) noexcept;
  void release_balance_hold(double margin, std::uint32_t clean_cycles) noexcept;
  bool balance_held() const noexcept { return balance_held_; }
  // [RT] The balance guard saw the margin shrink, short of a hold: with slow_on_shrink, every
  // learning joint's rate is halved (up to max_slowdown). `margin`, `reference` (m): the event's.
  void slow_down_all(double margin, double reference) noexcept;
  // [RT] The gait's stabiliser saturated `ticks` trajectory ticks since the last such event,
  // asking for at most `shift` against its `limit` (m): an event, nothing else.
  void stabiliser_saturated(double shift, double limit, std::uint32_t ticks) noexcept {
    tell(SupervisorEventKind::kStabiliserSaturated, kAllJoints, shift, limit, ticks);
  }
  // [RT] A joint's halvings of its learning rate now (0 when it learns at its own).
  std::uint32_t slowdown(std::size_t joint) const noexcept { return joints_[joint].slowdown; }

  // Any thread.
  void set_enabled(std::size_t joint, bool enabled) noexcept;
  bool enabled(std::size_t joint) const noexcept;
  void set_bypassed(std::size_t joint, bool bypassed) noexcept;
  bool bypassed(std::size_t joint) const noexcept;
  bool frozen(std::size_t joint) const noexcept;
  SupervisorCounters counters() const noexcept;
  JointDelayEstimate delay_estimate(std::size_t joint) const noexcept;
  // The main thread: the decisions, in order.
  rt::SpscRing<SupervisorEvent, 256>& events() noexcept { return *events_; }

 private:
  struct JointState {
    double best_rms = 0;
    double first_rise_rms = 0;  // of the rises that led to the last roll-back
    std::uint32_t rises = 0;
    std::uint32_t rollbacks_since_best = 0;
    bool have_best = false;
    bool on_trial = false;  // the cycle after a roll-back: the restored table runs, unlearned
    bool tripped_this_cycle = false;
    bool guard_frozen = false;
    bool diverged = false;          // frozen after repeated roll-backs
    std::uint32_t slowdown = 0;     // halvings of its learning rate
    std::uint32_t calm_cycles = 0;  // in a row without a rise or a shrinking margin
    bool have_start = false;        // the tables learning started from are checkpointed
  };
  void apply(std::size_t joint, void (*jointd_learner_ops::*op)(void*)) noexcept;
  void new_best(std::size_t joint, double rms) noexcept;
  void rebaseline(std::size_t joint, double rms) noexcept;  // the plant changed: a new best
  bool is_rise(const JointState& s, double rms) const noexcept;
  void judge_cycle(std::size_t joint, double rms) noexcept;
  void judge_trial(std::size_t joint, double rms) noexcept;
  void roll_back(std::size_t joint, double rms) noexcept;
  bool slow_down(std::size_t joint) noexcept;            // true if it was not yet at max_slowdown
  void slow_to_the_slowest(std::size_t joint) noexcept;  // max_slowdown halvings
  void keep_start() noexcept;
  void judge_speed(std::size_t joint, bool rise, double rms) noexcept;
  void tell(SupervisorEventKind kind, std::size_t joint, double value, double reference,
            std::uint32_t count = 0) noexcept;
  void publish(const SupervisorEvent& event) noexcept;
  void read_delay_estimates() noexcept;

  std::vector<std::vector<ControllerInstance*>> learners_;
  SupervisorSettings settings_;
  std::vector<JointState> joints_;
  std::unique_ptr<std::atomic<bool>[]> enabled_;
  std::unique_ptr<std::atomic<bool>[]> bypassed_;
  std::unique_ptr<std::atomic<bool>[]> frozen_;  // mirror of the RT state, for other threads
  std::uint32_t cycles_since_start_ = 0;
  bool any_learner_ = false;
  SupervisorEvent now_;  // time, tick and cycle of the next event
  std::unique_ptr<rt::SpscRing<SupervisorEvent, 256>> events_;
  std::atomic<std::uint64_t> events_dropped_{0};
  // The last delay estimate per joint, written on the RT thread, read by any.
  std::unique_ptr<rt::Seqlock<JointDelayEstimate>[]> delays_;
  std::vector<std::vector<std::uint32_t>> delay_counts_;  // per joint, per learner: last seen
  bool balance_held_ = false;
  bool balance_held_this_cycle_ = false;
  std::atomic<std::uint64_t> checkpoints_{0};
  std::atomic<std::uint64_t> rollbacks_{0};
  std::atomic<std::uint64_t> guard_trips_{0};
  std::atomic<std::uint64_t> rebaselines_{0};
  std::atomic<std::uint64_t> slowdowns_{0};
};

}  // namespace jointd::core
