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

namespace jointd::core {

inline constexpr std::size_t kMaxJoints = 32;

// A cycle's balance, from every joint-loop tick whose balance was measured. The excursion is
// the centre of pressure's RMS distance from its mean over the cycle (how far it travels, not
// where it sits); the margin says where it sits.
struct CycleBalance {
  double measured_s = 0;     // s, how long the balance was measured in the cycle; 0 = not at all
  double min_margin = 0;     // m, the smallest signed margin of the centre of pressure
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
        settings::number("cop_excursion_mm", &B::cop_excursion, 0, inf, "mm",
                         "RMS distance of the centre of pressure from its mean over the cycle",
                         0.001),
        settings::number("near_edge_s", &B::near_edge_s, 0, inf, "s",
                         "time the margin was below balance.near_edge_mm"),
    };
  }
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
  // [RT] One joint-loop tick's balance, `period` s long (ignored unless valid).
  void accumulate_balance(const balance::BalanceSample& sample, double period,
                          double near_edge) noexcept;
  // [RT] The cycle was cut short (the drives went off): its samples are dropped.
  void discard() noexcept;
  // [RT] The cycle is over at `end_time`: its record into `out`, and the sums start again. False,
  // `out` untouched, when no tick was accumulated since the last close.
  bool close(double end_time, CycleRecord& out) noexcept;

 private:
  std::vector<double> sum_sq_;
  std::vector<double> max_abs_;
  std::uint32_t samples_ = 0;
  std::uint32_t balance_samples_ = 0;
  double cop_sum_x_ = 0, cop_sum_y_ = 0, cop_sum_sq_ = 0;  // m, m, m²
  CycleRecord current_{};  // cycle, max_tilt, min_height, learning_frozen so far
};

}  // namespace jointd::core
