// The joints' state as the status and diagnostics replies tell it: positions, the velocity
// estimated from successive positions with the board firmware's filter (v += k (dq/dt - v)), and
// currents. A joint re-synchronised (its board lost, the robot back from a fault) restarts its
// velocity estimate from its next sample.
//
// Every position is checked before it is taken: "no reading" (the sentinel, or anything not a
// number), outside the joint's range by more than the tolerance, or further from the last one
// than the joint can move in the time between them (a step limit of max speed × elapsed +
// tolerance) makes that joint's reading invalid — it keeps its last good position, its velocity
// estimate is left alone — until a plausible position comes. So a velocity is never computed
// from a refused position, and never from a zero time gap.
//
// [RT] everything but construction; no allocation.
#pragma once

#include <jointd/hal/backend.hpp>

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>
#include <vector>

namespace jointd::socketcan {

enum class ReadingFault : std::uint8_t { kNone, kMissing, kOutOfRange, kImplausibleStep };
std::string_view describe(ReadingFault fault) noexcept;

struct ReadingLimits {
  double max_speed_rad_s = 20;  // the step limit's speed
  double tolerance_rad = 0.1;   // beyond the range, and on top of the step limit
};

struct TrackedJoint {
  double position = 0;
  double velocity = 0;
  double current = 0;
  bool sampled = false;                      // has a position at all
  std::uint64_t last_sample = 0;             // exchange of the latest position
  bool resync = true;                        // the next sample restarts the velocity estimate
  ReadingFault fault = ReadingFault::kNone;  // of the latest reading: not kNone, invalid
};

class JointTracker {
 public:
  // A gap of more than `stale_limit_ticks` exchanges between samples restarts the estimate too.
  JointTracker(std::span<const hal::JointInfo> joints, double period_s, double velocity_filter,
               std::uint32_t stale_limit_ticks, const ReadingLimits& limits);

  // A reading of `joint` in exchange `exchange`: taken, or refused and the joint invalid.
  ReadingFault sample(std::size_t joint, double position, std::uint64_t exchange) noexcept;
  void set_current(std::size_t joint, double current) noexcept { joints_[joint].current = current; }
  void resync(std::size_t joint) noexcept { joints_[joint].resync = true; }
  void resync_all() noexcept;

  const TrackedJoint& operator[](std::size_t joint) const noexcept { return joints_[joint]; }
  std::size_t size() const noexcept { return joints_.size(); }

 private:
  ReadingFault check(std::size_t joint, double position, std::uint64_t exchange) const noexcept;

  std::vector<TrackedJoint> joints_;
  std::vector<double> position_min_, position_max_;
  double period_;
  double velocity_filter_;
  std::uint32_t stale_limit_ticks_;
  ReadingLimits limits_;
};

}  // namespace jointd::socketcan
