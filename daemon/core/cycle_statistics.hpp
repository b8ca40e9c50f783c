// What the loop records of each motion cycle: per joint the RMS and largest tracking error, the
// body's largest tilt and lowest height, its balance (where the feet are measured), and which
// joints' learning ran frozen. The motion
// sequencer says when a cycle begins and ends; in between every cyclic trajectory tick adds its
// sample. Built off the RT path; the rest is [RT].
#pragma once

#include <jointd/controller_abi.h>
#include <jointd/hal/backend.hpp>
#include <jointd/settings/fields.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <limits>
#include <span>
#include <tuple>
#include <vector>

#include "balance/balance_estimator.hpp"
#include "motion/gait_motion.hpp"

namespace jointd::core {

inline constexpr std::size_t kMaxJoints = 32;

// A cycle's balance, from every joint-loop tick whose balance was measured. The excursion is
// the centre of pressure's RMS distance from its mean over the cycle (how far it travels, not
// where it sits); the margin says where it sits.
struct CycleBalance {
  double measured_s = 0;  // s, how long the balance was measured in the cycle; 0 = not at all
  double min_margin = 0;  // m, the smallest signed margin of the centre of pressure
  // m, the same over the stance phases: a gait's single supports (its double supports and the
  // swing's lift-off and touch-down put the centre of pressure on an edge by design), every
  // tick of any other motion. The balance guard judges a cycle by it.
  double stance_min_margin = 0;
  double cop_excursion = 0;  // m
  double near_edge_s = 0;    // s, with the margin below balance.near_edge_mm

  static constexpr auto fields() {
    using B = CycleBalance;
    constexpr double inf = std::numeric_limits<double>::infinity();
    return std::tuple{
        settings::number("measured_s", &B::measured_s, 0, inf, "s",
                         "time the feet's balance was measured in the cycle"),
        settings::number("min_margin_mm", &B::min_margin, -inf, inf, "mm",
                         "smallest margin of the centre of pressure to the support polygon's edge "
                         "(negative: outside)",
                         0.001),
        settings::number("stance_min_margin_mm", &B::stance_min_margin, -inf, inf, "mm",
                         "the same over the stance phases only: a gait's single supports, every "
                         "tick of other motions (the balance guard's figure)",
                         0.001),
        settings::number("cop_excursion_mm", &B::cop_excursion, 0, inf, "mm",
                         "RMS distance of the centre of pressure from its mean over the cycle",
                         0.001),
        settings::number("near_edge_s", &B::near_edge_s, 0, inf, "s",
                         "time the margin was below balance.near_edge_mm"),
    };
  }
};

// A gait cycle's walk (all zero for other motions): how far the pelvis went (the backend's base
// pose, where it has one), the steps the plan began, and the measured ZMP against the plan's.
struct CycleGait {
  double distance = 0;        // m, the pelvis's travel on the ground from the cycle's start
  std::uint64_t steps = 0;    // steps begun in the cycle
  double zmp_error = 0;       // m, RMS of measured less planned ZMP in single support
  double zmp_measured_s = 0;  // s, single support with the ZMP measured

  static constexpr auto fields() {
    using G = CycleGait;
    constexpr double inf = std::numeric_limits<double>::infinity();
    return std::tuple{
        settings::number("distance_m", &G::distance, 0, inf, "m",
                         "the pelvis's travel over the ground (where the backend places the base)"),
        settings::counter("steps", &G::steps, "steps the gait's plan began"),
        settings::number("zmp_error_mm", &G::zmp_error, 0, inf, "mm",
                         "RMS distance of the measured ZMP (the feet's load cells) from the "
                         "planned, in single support",
                         0.001),
        settings::number("zmp_measured_s", &G::zmp_measured_s, 0, inf, "s",
                         "single support time the ZMP was measured"),
    };
  }
};

// The walk so far, summed from its cycles: distance and steps added, the ZMP error's RMS over all
// the measured single support (each cycle's weighted by its time). The run report and the live
// view's cycles channel both sum this way.
class WalkTotals {
 public:
  void add(const CycleGait& cycle) noexcept;
  [[nodiscard]] CycleGait total() const noexcept;

 private:
  CycleGait sum_;
  double error_sq_s_ = 0;  // m² s
};

// RMS and largest tracking error (rad) of each joint over one motion cycle, at 50 Hz.
struct CycleRecord {
  std::uint64_t cycle = 0;   // of its motion: counts from 0 again at each start or switch
  std::uint32_t motion = 0;  // the index of the motion in the trajectory's library
  double end_time = 0;
  std::uint32_t joint_count = 0;
  std::array<double, kMaxJoints> rms{};
  std::array<double, kMaxJoints> max_abs{};
  double max_tilt = 0;    // rad, largest body roll or pitch in the cycle
  double min_height = 0;  // m, lowest pelvis height in the cycle
  // Bit j: joint j's learning stages ran frozen (supervisor, switched off, invalid sample) in at
  // least one trajectory tick of the cycle.
  std::uint32_t learning_frozen = 0;
  CycleBalance balance;
  CycleGait gait;
};
static_assert(kMaxJoints <= 32, "CycleRecord::learning_frozen holds a bit per joint");

class CycleStatistics {
 public:
  explicit CycleStatistics(std::size_t joints);

  // [RT] Cycle `cycle` of motion `motion` begins with the body as `base` shows it.
  void begin(std::uint64_t cycle, const hal::BaseState& base, std::uint32_t motion = 0) noexcept;
  // [RT] Joint `joint`'s learning ran frozen in this cycle.
  void mark_frozen(std::size_t joint) noexcept { current_.learning_frozen |= 1u << joint; }
  // [RT] One trajectory tick: each joint's error q_des - q_meas, and the body.
  void accumulate(std::span<const jointd_joint_signals> signals,
                  const hal::BaseState& base) noexcept;
  // [RT] A gait's trajectory tick: the plan's point (its steps are counted).
  void accumulate_gait(const motion::GaitPoint& plan) noexcept;
  // [RT] One joint-loop tick's balance, `period` s long (ignored unless valid); `plan` the
  // gait's planned point, nullptr for other motions.
  void accumulate_balance(const balance::BalanceSample& sample, double period, double near_edge,
                          const motion::GaitPoint* plan) noexcept;
  // [RT] The cycle was cut short (the drives went off): its samples are dropped.
  void discard() noexcept;
  // [RT] The cycle is over at `end_time`, the body as `base` shows it: its record into `out`, and
  // the sums start again. False, `out` untouched, when no tick was accumulated since the last
  // close.
  bool close(double end_time, const hal::BaseState& base, CycleRecord& out) noexcept;

 private:
  std::vector<double> sum_sq_;
  std::vector<double> max_abs_;
  std::uint32_t samples_ = 0;
  std::uint32_t balance_samples_ = 0;
  std::uint32_t stance_samples_ = 0;
  double zmp_error_sq_ = 0;  // m², over the single supports' ticks
  std::uint32_t zmp_samples_ = 0;
  long last_step_ = -1;  // the plan's step at the last gait tick; -1 none yet
  hal::BaseState start_base_{};
  double cop_sum_x_ = 0, cop_sum_y_ = 0, cop_sum_sq_ = 0;  // m, m, m²
  CycleRecord current_{};  // cycle, max_tilt, min_height, learning_frozen so far
};

}  // namespace jointd::core
