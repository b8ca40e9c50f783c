// Where the time of each tick goes, as ros2_control's controller manager measures it per
// controller and per hardware component: the backend's read, write and advance, the balance
// estimate, the 50 Hz trajectory task (and within it the motion's set-points and the supervisor),
// the velocity loops, the whole tick, and each controller plugin (all its instances in one tick,
// e.g. FAM on six joints) and each of its instances (FAM on the left knee). Every figure is a
// log-linear histogram of nanoseconds (1 ns buckets to 16 ns, then 16 a doubling: 6 % resolution,
// up to 68 s) filled from CLOCK_MONOTONIC reads on the RT thread; a stage over its budget
// (`daemon.stage_timing`) is counted there and logged from the main thread at a bounded rate
// (StageBudgetWarnings). Timing only measures: the loop does the same with it on or off.
//
// [RT] now(), record(), add_controller(), close_tick(): no allocation, no lock, bounded work
// (two clock reads a stage, one bucket store). Everything else is for other threads: they read
// the histograms' relaxed atomic buckets, which one writer fills.
#pragma once

#include <jointd/rt/log_histogram.hpp>
#include <jointd/rt/rate_limited_counter.hpp>

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include <jointd/settings/fields.hpp>

namespace jointd::core {

// Nanoseconds, 16 buckets a doubling from 16 ns to 2^36 ns (68.7 s), then overflow.
using DurationHistogram = rt::LogLinearHistogram<1, 4, 4, 32>;

enum class Stage : std::uint8_t {
  kRead,
  kBalance,
  kTrajectory,
  kMotion,
  kSupervisor,
  kVelocity,
  kWrite,
  kAdvance,
  kTick,
};
inline constexpr std::size_t kStageCount = 9;

struct StageInfo {
  std::string_view name;
  std::string_view doc;
};

// In the order a tick runs them; the names stats, the report and the budgets' keys use.
inline constexpr std::array<StageInfo, kStageCount> kStages{{
    {"read", "the backend's read: joints, boards, feet (on CAN: the boards' replies awaited)"},
    {"balance", "the balance estimate from the feet's load cells, every tick (with an estimate)"},
    {"trajectory",
     "the 50 Hz trajectory task as a whole, every fifth tick: motion, supervisor, the "
     "trajectory-rate controllers and each joint's command"},
    {"motion", "within the trajectory task: the motion's set-points (sequencer or stream)"},
    {"supervisor",
     "within the trajectory task: the cycle's close and statistics, the learning supervisor and "
     "its balance guard"},
    {"velocity", "the velocity loops of every joint (their controllers, checks and clamps)"},
    {"write", "the backend's write: the commands to the drives"},
    {"advance", "the backend's advance: a step of the simulated plant; nothing on hardware"},
    {"tick", "the whole tick, from the read to the advance"},
}};

// `daemon.stage_timing`: the switch and each stage's budget (s, shown in us; 0 = none).
struct StageTimingSettings {
  bool enabled = true;
  double read = 2e-3;
  double balance = 200e-6;
  double trajectory = 1e-3;
  double motion = 200e-6;
  double supervisor = 200e-6;
  double velocity = 500e-6;
  double write = 500e-6;
  double advance = 0;
  double tick = 3e-3;
  double controller = 200e-6;  // each controller plugin: all its instances in one tick

  double budget(Stage stage) const noexcept {
    return this->*kStageBudgets[static_cast<std::size_t>(stage)];
  }

  static constexpr auto fields() {
    using S = StageTimingSettings;
    return std::tuple{
        settings::flag("enabled", &S::enabled,
                       "time every stage of every tick (two clock reads a stage; off only to "
                       "measure what that costs)"),
        budget_us("read_us", &S::read, "the backend's read"),
        budget_us("balance_us", &S::balance, "the balance estimate"),
        budget_us("trajectory_us", &S::trajectory, "the trajectory task as a whole"),
        budget_us("motion_us", &S::motion, "the motion's set-points"),
        budget_us("supervisor_us", &S::supervisor, "the supervisor's part"),
        budget_us("velocity_us", &S::velocity, "the velocity loops, every joint's"),
        budget_us("write_us", &S::write, "the backend's write"),
        budget_us("advance_us", &S::advance, "the backend's advance (a simulated plant's step)"),
        budget_us("tick_us", &S::tick, "the whole tick (GuRoo's period is 4000 us)"),
        budget_us("controller_us", &S::controller,
                  "each controller plugin, all its instances in one tick"),
    };
  }

 private:
  // In the order of Stage.
  static constexpr std::array<double StageTimingSettings::*, kStageCount> kStageBudgets{
      &StageTimingSettings::read,       &StageTimingSettings::balance,
      &StageTimingSettings::trajectory, &StageTimingSettings::motion,
      &StageTimingSettings::supervisor, &StageTimingSettings::velocity,
      &StageTimingSettings::write,      &StageTimingSettings::advance,
      &StageTimingSettings::tick};

  // A budget: up to a second, kept in s and shown in us.
  static constexpr settings::Field<StageTimingSettings, double> budget_us(
      std::string_view key, double StageTimingSettings::*member, std::string_view what) noexcept {
    return settings::number(key, member, 0, 1e6, "us", what, 1e-6);
  }
};

// One stage's or controller's figures, as stats, the report and the live view show them.
struct StageSummary {
  std::uint64_t samples = 0;
  double p50_us = 0;  // the lower edge of the median's bucket
  double p99_us = 0;
  double max_us = 0;     // exact
  double budget_us = 0;  // 0: none
  std::uint64_t over_budget = 0;

  static constexpr auto fields() {
    using S = StageSummary;
    constexpr double inf = std::numeric_limits<double>::infinity();
    return std::tuple{
        settings::counter("samples", &S::samples,
                          "ticks the stage ran in (a controller: ticks any of its instances ran)"),
        settings::number("p50_us", &S::p50_us, 0, inf, "us",
                         "median time, truncated to its bucket (within 6 %)"),
        settings::number("p99_us", &S::p99_us, 0, inf, "us",
                         "99th percentile, truncated to its bucket (within 6 %)"),
        settings::number("max_us", &S::max_us, 0, inf, "us", "longest time, exact"),
        settings::number("budget_us", &S::budget_us, 0, inf, "us",
                         "its budget (daemon.stage_timing); 0 = none"),
        settings::counter("over_budget", &S::over_budget, "times it took longer than its budget"),
    };
  }
};

// A controller plugin as timed: all its instances (one a joint) add up into one figure per tick.
struct TimedController {
  std::string name;         // the plugin's descriptor name
  bool joint_rate = false;  // runs in the 250 Hz velocity loop, else at the trajectory rate
  std::size_t instances = 0;
};

// One instance of a controller plugin, timed on its own: each of its updates is a sample. It has
// no budget of its own (the plugin's budget is for all its instances in a tick).
struct TimedInstance {
  std::size_t controller = 0;  // its plugin's slot
  std::string joint;           // the joint it runs on
};

// Where a controller instance's time goes: its plugin's slot and its own.
struct TimingSlot {
  std::size_t controller = 0;
  std::size_t instance = 0;
};

class StageTiming {
 public:
  using Time = std::chrono::nanoseconds;  // on CLOCK_MONOTONIC (libstdc++'s steady_clock)

  // Off-RT; `controllers` and `instances` in the order of the slots add_controller() takes.
  StageTiming(const StageTimingSettings& settings, std::vector<TimedController> controllers,
              std::vector<TimedInstance> instances);

  // [RT] The time now; 0 with timing off.
  Time now() const noexcept {
    return enabled_ ? std::chrono::steady_clock::now().time_since_epoch() : Time{0};
  }
  // [RT] `stage` ran from `start` to now: into its histogram, counted when over budget.
  // Returns now (the start of what follows).
  Time record(Stage stage, Time start) noexcept {
    if (!enabled_) return Time{0};
    const Time end = now();
    entry(static_cast<std::size_t>(stage)).add(end - start);
    return end;
  }
  // [RT] The controller instance in `slot` ran from `start` to now: a sample of the instance,
  // and added to its controller's total of this tick.
  void add_controller(TimingSlot slot, Time start) noexcept {
    if (!enabled_) return;
    const Time took = now() - start;
    entries_[instance_entry(slot.instance)].add(took);
    Time& pending = pending_[slot.controller];
    pending = (pending < Time{0} ? Time{0} : pending) + took;
  }
  // [RT] The tick is done: each controller that ran in it records its total.
  void close_tick() noexcept;

  bool enabled() const noexcept { return enabled_; }
  StageSummary stage(Stage stage) const noexcept {
    return entries_[static_cast<std::size_t>(stage)].summary();
  }
  const std::vector<TimedController>& controllers() const noexcept { return controllers_; }
  StageSummary controller(std::size_t slot) const noexcept {
    return entries_[kStageCount + slot].summary();
  }
  const std::vector<TimedInstance>& instances() const noexcept { return instances_; }
  StageSummary instance(std::size_t index) const noexcept {
    return entries_[instance_entry(index)].summary();
  }
  // A stage's or controller's name, by entry: the stages first, then the controllers (the
  // instances, which have no budget, after them are not entries of these).
  std::size_t entry_count() const noexcept { return kStageCount + controllers_.size(); }
  std::string_view entry_name(std::size_t index) const noexcept {
    return index < kStageCount ? kStages[index].name : controllers_[index - kStageCount].name;
  }
  StageSummary entry_summary(std::size_t index) const noexcept { return entries_[index].summary(); }
  std::uint64_t over_budget(std::size_t index) const noexcept {
    return entries_[index].over_budget.load(std::memory_order_relaxed);
  }

 private:
  struct Entry {
    DurationHistogram histogram;
    std::atomic<std::uint64_t> over_budget{0};
    Time budget{0};  // 0: none

    void add(Time duration) noexcept {
      histogram.record(duration);
      if (budget > Time{0} && duration > budget) {
        over_budget.store(over_budget.load(std::memory_order_relaxed) + 1,
                          std::memory_order_relaxed);
      }
    }
    StageSummary summary() const noexcept;
  };
  Entry& entry(std::size_t index) noexcept { return entries_[index]; }
  std::size_t instance_entry(std::size_t index) const noexcept {
    return kStageCount + controllers_.size() + index;
  }

  bool enabled_;
  std::vector<TimedController> controllers_;
  std::vector<TimedInstance> instances_;
  std::unique_ptr<Entry[]> entries_;  // the stages, the controllers, then the instances
  std::vector<Time> pending_;         // per controller: this tick's total; negative: not run
};

// The main thread's log of the stages over their budget: at most one line an interval, naming
// each stage and controller whose count grew since the last line. The RT thread only counts.
class StageBudgetWarnings {
 public:
  using Clock = rt::RateLimitedCounter::Clock;

  StageBudgetWarnings(const StageTiming& timing, Clock::duration interval, Clock::time_point start);

  // "over budget in the last 5.0 s: read 3 times (budget 2000 us, longest 2412.3 us), fam 1 time
  // (...); 4 in all" when a line is due, else nullopt.
  std::optional<std::string> poll(Clock::time_point now);

 private:
  const StageTiming& timing_;
  rt::RateLimitedCounter counter_;
  std::vector<std::uint64_t> counts_;    // per entry, as of this poll
  std::vector<std::uint64_t> reported_;  // per entry, as of the last line
};

}  // namespace jointd::core
