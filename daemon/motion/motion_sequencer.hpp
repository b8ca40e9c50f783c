// The motion's state machine of the 50 Hz task: the run's trajectory until a stop is asked for,
// then the end of the current cycle, then the rest posture held still until a start asks for the
// motion again from phase 0 of a new cycle 0. A motion with a lead-out (a gait's stop steps)
// plays it from the cycle's end — before a switch too — and holds its end, its rest posture; a
// start from there plays the lead-in again, once the hold has lasted the motion's
// restart_standing_s() (a start earlier waits for it, a stop cancels it). A start of another motion
// of the library while one runs finishes the current cycle and blends from there into the other
// (Trajectory::blend_into); from the held rest posture it settles into the other's. While it waits
// (wait(): the drives wait for an operator) it holds a posture the loop keeps where the joints are
// (follow()), and a start then runs the whole trajectory from that posture: the settle to the rest
// posture, then the cycles. Pure: time and a request in, setpoints and the events the loop acts on
// (a cycle ended, one began, the cyclic motion started) out. Built off the RT path; the rest is
// [RT]: no allocation, no exception.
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
  bool motion_changed = false;  // another motion of the library is current from this tick on
};

// A start of the motion that is current (the one the trajectory runs or last ran).
inline constexpr std::size_t kCurrentMotion = ~std::size_t{0};

class MotionSequencer {
 public:
  // `trajectory` must outlive the sequencer; `joints` is its joint count.
  MotionSequencer(Trajectory& trajectory, std::size_t joints);

  // [RT] The setpoints at `time` s of the loop, after `request`; a start is of `motion`, an index
  // of the trajectory's library.
  MotionEvents advance(double time, MotionRequest request,
                       std::size_t motion = kCurrentMotion) noexcept;
  // [RT] Stop where the setpoints are, standing still, until a start; a stop request is void.
  void wait() noexcept;
  // [RT] While waiting: the joint's held position is `position` (where it is measured).
  void follow(std::size_t joint, double position) noexcept {
    if (waiting_) position_[joint] = position;
  }

  const Setpoints& setpoints() const noexcept { return setpoints_; }
  bool held() const noexcept { return held_; }
  bool waiting() const noexcept { return waiting_; }
  // The motion a switch waits for the end of the current cycle to blend into; kCurrentMotion:
  // none.
  std::size_t pending_switch() const noexcept { return next_; }

 private:
  void hold_rest_posture() noexcept;
  void hold_from(double time) noexcept;
  void restart(double time, std::size_t wanted) noexcept;
  void play_lead_out(double time) noexcept;
  bool run_trajectory(double time, bool was_cyclic) noexcept;

  Trajectory* trajectory_;
  std::vector<double> position_;
  std::vector<double> velocity_;
  Setpoints setpoints_;
  double origin_ = 0;                  // trajectory time = loop time - origin
  bool stopping_ = false;              // a stop waits for the end of the current cycle
  std::size_t next_ = kCurrentMotion;  // a switch waits for the end of the current cycle
  bool leaving_ = false;               // playing the motion's lead-out, from origin_
  bool held_ = false;                  // stopped: holding the rest posture
  double held_since_ = 0;              // loop time the hold began
  bool restart_waits_ = false;         // a start of the held motion waits for its standing
  bool waiting_ = false;               // holding a posture the loop gives until a start
};

}  // namespace jointd::motion
