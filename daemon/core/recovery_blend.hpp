// A joint whose samples come back valid after a fault (a stale or safe board, re-armed) does not
// get the whole position error it gathered meanwhile at once: its q_cmd blends from the position
// it came back at into the motion's over a fixed number of trajectory ticks, along the smoothstep
// w(p) = 3p^2 - 2p^3, and its v_des is scaled by w. Built off the RT path; the rest is [RT].
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace jointd::core {

// The blend weight at progress p in [0, 1]: 0 and 1 with zero slope at both ends.
inline double smoothstep(double p) noexcept {
  return p * p * (3.0 - 2.0 * p);
}

class RecoveryBlend {
 public:
  // `ticks` trajectory ticks per blend; 0 = none, a joint gets its command at once.
  RecoveryBlend(std::size_t joints, std::uint32_t ticks);
  // The ticks of a blend of `blend_s` seconds at a trajectory task of `trajectory_period` s.
  static std::uint32_t ticks_for(double blend_s, double trajectory_period) noexcept;

  // [RT] Once per trajectory tick per joint, with its sample: a joint seen invalid is lost, and
  // when it is valid again its blend starts from `position`. True while it blends.
  // Inline, like apply(): both run for every joint, and a call into another unit costs the tick.
  bool observe(std::size_t joint, bool valid, double position) noexcept {
    if (!valid) {
      lost_[joint] = 1;
    } else if (lost_[joint] != 0) {
      lost_[joint] = 0;
      from_[joint] = position;
      left_[joint] = ticks_;
    }
    return left_[joint] > 0;
  }
  // [RT] The joint was not driven after all this tick (a value of its loop was not a number).
  void lose(std::size_t joint) noexcept { lost_[joint] = 1; }
  // [RT] Not driven at its last observe(): before this tick's, not driven in the previous tick.
  bool lost(std::size_t joint) const noexcept { return lost_[joint] != 0; }
  // [RT] A blending joint's q_cmd and v_des moved toward where it came back; uses up one tick.
  void apply(std::size_t joint, double& commanded, double& feedforward) noexcept {
    if (left_[joint] == 0) return;
    const double w = smoothstep(1.0 - static_cast<double>(left_[joint]) / ticks_);
    commanded = from_[joint] + w * (commanded - from_[joint]);
    feedforward *= w;
    --left_[joint];
  }

  std::uint32_t ticks() const noexcept { return ticks_; }

 private:
  std::vector<char> lost_;
  std::vector<double> from_;
  std::vector<std::uint32_t> left_;
  std::uint32_t ticks_;
};

}  // namespace jointd::core
