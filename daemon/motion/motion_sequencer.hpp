// The motion's state machine of the 50 Hz task: the run's trajectory until a stop is asked for,
// then the end of the current cycle, then the rest posture held still until a start asks for the
// motion again from phase 0 of a new cycle 0. Pure: time and a request in, setpoints and the
// events the loop acts on (a cycle ended, one began, the cyclic motion started) out. Built off
// the RT path; advance() is [RT]: no allocation, no exception.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

#include "motion/motion.hpp"

namespace jointd::motion {

enum class MotionRequest : int { kNone, kStart, kStop };

struct MotionEvents {
  bool cycle_ended = false;     // the cycle of the previous tick is over (a new one, or the stop)
  bool cycle_started = false;   // these setpoints are the first of a cycle
  bool motion_started = false;  // the cyclic motion starts: the run's first cycle or a restart
};

class MotionSequencer {
 public:
  // `trajectory` must outlive the sequencer; `joints` is its joint count.
  MotionSequencer(const Trajectory& trajectory, std::size_t joints);

  // [RT] The setpoints at `time` s of the loop, after `request`.
  MotionEvents advance(double time, MotionRequest request) noexcept;

  const Setpoints& setpoints() const noexcept { return setpoints_; }
  bool held() const noexcept { return held_; }

 private:
  void hold_rest_posture() noexcept;

  const Trajectory* trajectory_;
  std::vector<double> position_;
  std::vector<double> velocity_;
  Setpoints setpoints_;
  double origin_ = 0;      // trajectory time = loop time - origin
  bool stopping_ = false;  // a stop waits for the end of the current cycle
  bool held_ = false;      // stopped: holding the rest posture
};

}  // namespace jointd::motion
