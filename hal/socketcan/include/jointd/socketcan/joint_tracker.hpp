// The joints' state as the status and diagnostics replies tell it: positions, the velocity
// estimated from successive positions with the board firmware's filter (v += k (dq/dt - v)), and
// currents. A joint re-synchronised (its board lost, the robot back from a fault) restarts its
// velocity estimate from its next sample.
//
// [RT] everything but construction; no allocation.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace jointd::socketcan {

struct TrackedJoint {
  double position = 0;
  double velocity = 0;
  double current = 0;
  bool sampled = false;           // has a position at all
  std::uint64_t last_sample = 0;  // exchange of the latest position
  bool resync = true;             // the next sample restarts the velocity estimate
};

class JointTracker {
 public:
  // A gap of more than `stale_limit_ticks` exchanges between samples restarts the estimate too.
  JointTracker(std::size_t joints, double period_s, double velocity_filter,
               std::uint32_t stale_limit_ticks);

  // A fresh position of `joint` in exchange `exchange`.
  void sample(std::size_t joint, double position, std::uint64_t exchange) noexcept;
  void set_current(std::size_t joint, double current) noexcept { joints_[joint].current = current; }
  void resync(std::size_t joint) noexcept { joints_[joint].resync = true; }
  void resync_all() noexcept;

  const TrackedJoint& operator[](std::size_t joint) const noexcept { return joints_[joint]; }
  std::size_t size() const noexcept { return joints_.size(); }

 private:
  std::vector<TrackedJoint> joints_;
  double period_;
  double velocity_filter_;
  std::uint32_t stale_limit_ticks_;
};

}  // namespace jointd::socketcan
