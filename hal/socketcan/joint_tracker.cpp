#include <jointd/socketcan/joint_tracker.hpp>

namespace jointd::socketcan {

JointTracker::JointTracker(std::size_t joints, double period_s, double velocity_filter,
                           std::uint32_t stale_limit_ticks)
    : joints_(joints),
      period_(period_s),
      velocity_filter_(velocity_filter),
      stale_limit_ticks_(stale_limit_ticks) {}

void JointTracker::sample(std::size_t index, double position, std::uint64_t exchange) noexcept {
  TrackedJoint& joint = joints_[index];
  const std::uint64_t gap = exchange - joint.last_sample;
  if (joint.resync || gap > stale_limit_ticks_) {
    joint.velocity = 0;
  } else {
    const double rate = (position - joint.position) / (period_ * static_cast<double>(gap));
    joint.velocity += velocity_filter_ * (rate - joint.velocity);
  }
  joint.position = position;
  joint.last_sample = exchange;
  joint.sampled = true;
  joint.resync = false;
}

void JointTracker::resync_all() noexcept {
  for (TrackedJoint& joint : joints_) joint.resync = true;
}

}  // namespace jointd::socketcan
