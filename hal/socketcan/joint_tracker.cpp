#include <jointd/socketcan/joint_tracker.hpp>

#include <cmath>

namespace jointd::socketcan {

std::string_view describe(ReadingFault fault) noexcept {
  switch (fault) {
    case ReadingFault::kNone:
      return "valid";
    case ReadingFault::kMissing:
      return "no reading";
    case ReadingFault::kOutOfRange:
      return "outside the joint's range";
    case ReadingFault::kImplausibleStep:
      return "a step beyond the joint's speed";
  }
  return "?";
}

JointTracker::JointTracker(std::span<const hal::JointInfo> joints, double period_s,
                           double velocity_filter, std::uint32_t stale_limit_ticks,
                           const ReadingLimits& limits)
    : joints_(joints.size()),
      period_(period_s),
      velocity_filter_(velocity_filter),
      stale_limit_ticks_(stale_limit_ticks),
      limits_(limits) {
  for (const hal::JointInfo& joint : joints) {
    position_min_.push_back(joint.position_min);
    position_max_.push_back(joint.position_max);
  }
}

ReadingFault JointTracker::check(std::size_t index, double position,
                                 std::uint64_t exchange) const noexcept {
  if (!std::isfinite(position)) return ReadingFault::kMissing;
  if (position < position_min_[index] - limits_.tolerance_rad ||
      position > position_max_[index] + limits_.tolerance_rad) {
    return ReadingFault::kOutOfRange;
  }
  const TrackedJoint& joint = joints_[index];
  if (joint.sampled && !joint.resync) {
    const double elapsed = period_ * static_cast<double>(exchange - joint.last_sample);
    if (std::fabs(position - joint.position) >
        limits_.max_speed_rad_s * elapsed + limits_.tolerance_rad) {
      return ReadingFault::kImplausibleStep;
    }
  }
  return ReadingFault::kNone;
}

ReadingFault JointTracker::sample(std::size_t index, double position,
                                  std::uint64_t exchange) noexcept {
  TrackedJoint& joint = joints_[index];
  joint.fault = check(index, position, exchange);
  if (joint.fault != ReadingFault::kNone) return joint.fault;
  const std::uint64_t gap = exchange - joint.last_sample;
  if (joint.resync || gap > stale_limit_ticks_) {
    joint.velocity = 0;
  } else if (gap > 0) {  // a second reading of one exchange carries no time: no rate from it
    const double rate = (position - joint.position) / (period_ * static_cast<double>(gap));
    joint.velocity += velocity_filter_ * (rate - joint.velocity);
  }
  joint.position = position;
  joint.last_sample = exchange;
  joint.sampled = true;
  joint.resync = false;
  return ReadingFault::kNone;
}

void JointTracker::resync_all() noexcept {
  for (TrackedJoint& joint : joints_) joint.resync = true;
}

}  // namespace jointd::socketcan
