// What the loop records of each motion cycle: per joint the RMS and largest tracking error, the
// body's largest tilt and lowest height, and which joints' learning ran frozen. The motion
// sequencer says when a cycle begins and ends; in between every cyclic trajectory tick adds its
// sample. Built off the RT path; the rest is [RT].
#pragma once

#include <jointd/controller_abi.h>
#include <jointd/hal/backend.hpp>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace jointd::core {

inline constexpr std::size_t kMaxJoints = 32;

// RMS and largest tracking error (rad) of each joint over one motion cycle, at 50 Hz.
struct CycleRecord {
  std::uint64_t cycle = 0;
  double end_time = 0;
  std::uint32_t joint_count = 0;
  std::array<double, kMaxJoints> rms{};
  std::array<double, kMaxJoints> max_abs{};
  double max_tilt = 0;    // rad, largest body roll or pitch in the cycle
  double min_height = 0;  // m, lowest pelvis height in the cycle
  // Bit j: joint j's learning stages ran frozen (supervisor, switched off, invalid sample) in at
  // least one trajectory tick of the cycle.
  std::uint32_t learning_frozen = 0;
};
static_assert(kMaxJoints <= 32, "CycleRecord::learning_frozen holds a bit per joint");

class CycleStatistics {
 public:
  explicit CycleStatistics(std::size_t joints);

  // [RT] Cycle `cycle` begins with the body as `base` shows it.
  void begin(std::uint64_t cycle, const hal::BaseState& base) noexcept;
  // [RT] Joint `joint`'s learning ran frozen in this cycle.
  void mark_frozen(std::size_t joint) noexcept { current_.learning_frozen |= 1u << joint; }
  // [RT] One trajectory tick: each joint's error q_des - q_meas, and the body.
  void accumulate(std::span<const jointd_joint_signals> signals,
                  const hal::BaseState& base) noexcept;
  // [RT] The cycle was cut short (the drives went off): its samples are dropped.
  void discard() noexcept;
  // [RT] The cycle is over at `end_time`: its record into `out`, and the sums start again. False,
  // `out` untouched, when no tick was accumulated since the last close.
  bool close(double end_time, CycleRecord& out) noexcept;

 private:
  std::vector<double> sum_sq_;
  std::vector<double> max_abs_;
  std::uint32_t samples_ = 0;
  CycleRecord current_{};  // cycle, max_tilt, min_height, learning_frozen so far
};

}  // namespace jointd::core
