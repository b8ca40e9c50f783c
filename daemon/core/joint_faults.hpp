// A value that is not a number never drives a motor. Any non-finite value in a joint's loop — its
// measurement, its desired position or velocity, the learned correction, the velocity loop's
// output — makes the joint invalid until every value is finite again: its command is zero (a servo
// holds its last valid target) and its learning is frozen. This records, per joint, what the
// trajectory tick and the joint loop last found, counts each onset and tells the main thread of
// every onset and every return (a ring: the RT thread does not log). Built off the RT path; the
// rest is [RT].
#pragma once

#include <jointd/rt/spsc_ring.hpp>

#include <atomic>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace jointd::core {

enum class NonFinite : std::uint8_t {
  kNone,          // every value finite
  kMeasurement,   // position, velocity or current from the HAL
  kDesired,       // the motion's position or velocity
  kCorrection,    // the trajectory-rate stages' learned correction
  kMotorCommand,  // the velocity loop's output
};

// "measured state", "desired state", ... for log lines.
const char* describe(NonFinite cause) noexcept;

inline bool all_finite(double a, double b) noexcept {
  return std::isfinite(a) && std::isfinite(b);
}

// A joint's onset (cause is what was not finite) or return (cause kNone) at `time` s.
struct JointFaultEvent {
  double time = 0;
  std::uint32_t joint = 0;
  NonFinite cause = NonFinite::kNone;
};

class JointFaults {
 public:
  explicit JointFaults(std::size_t joints);

  // [RT] What this trajectory tick found in the joint's measurement, set-point and correction.
  void set_trajectory(std::size_t joint, NonFinite found, double time) noexcept {
    trajectory_[joint] = found;
    settle(joint, time);
  }
  // [RT] What this joint-loop tick found in the measurement and the velocity loop's output.
  void set_joint_loop(std::size_t joint, NonFinite found, double time) noexcept {
    joint_loop_[joint] = found;
    settle(joint, time);
  }
  bool invalid(std::size_t joint) const noexcept { return reported_[joint] != NonFinite::kNone; }
  bool trajectory_invalid(std::size_t joint) const noexcept {
    return trajectory_[joint] != NonFinite::kNone;
  }
  bool joint_loop_invalid(std::size_t joint) const noexcept {
    return joint_loop_[joint] != NonFinite::kNone;
  }

  // Any thread.
  std::uint64_t onsets() const noexcept { return onsets_.load(std::memory_order_relaxed); }
  // The main thread: onsets and returns, in order.
  rt::SpscRing<JointFaultEvent, 256>& events() noexcept { return *events_; }

 private:
  void settle(std::size_t joint, double time) noexcept {
    const NonFinite now =
        trajectory_[joint] != NonFinite::kNone ? trajectory_[joint] : joint_loop_[joint];
    const bool was_invalid = reported_[joint] != NonFinite::kNone;
    const bool is_invalid = now != NonFinite::kNone;
    reported_[joint] = now;
    if (was_invalid == is_invalid) return;
    if (is_invalid) onsets_.fetch_add(1, std::memory_order_relaxed);
    // A full ring loses the line, never the counted onset or the zero command.
    (void)events_->try_push(JointFaultEvent{time, static_cast<std::uint32_t>(joint), now});
  }

  std::vector<NonFinite> trajectory_;
  std::vector<NonFinite> joint_loop_;
  std::vector<NonFinite> reported_;  // what the last onset said; kNone while valid
  std::atomic<std::uint64_t> onsets_{0};
  std::unique_ptr<rt::SpscRing<JointFaultEvent, 256>> events_;
};

}  // namespace jointd::core
