#include "motion/motion_sequencer.hpp"

#include <algorithm>

namespace jointd::motion {

MotionSequencer::MotionSequencer(Trajectory& trajectory, std::size_t joints)
    : trajectory_(&trajectory), position_(joints, 0.0), velocity_(joints, 0.0) {
  setpoints_.position = position_;
  setpoints_.velocity = velocity_;
}

MotionEvents MotionSequencer::advance(double time, MotionRequest request,
                                      std::size_t motion) noexcept {
  const std::size_t before = trajectory_->current();
  const std::size_t wanted = motion == kCurrentMotion ? before : motion;
  if (waiting_) {
    if (request != MotionRequest::kStart) return MotionEvents{};
    waiting_ = false;
    trajectory_->select(wanted);
    trajectory_->restart_from(position_);
    origin_ = time;  // the whole trajectory: settle from the held posture, then cycle 0
  } else if (request == MotionRequest::kStart && held_) {
    held_ = false;
    if (wanted == before) {
      // Resume at phase 0 of a new cycle 0, past a lead-in.
      origin_ = time - trajectory_->settle_time() - trajectory_->motion().lead_in_s();
    } else {
      trajectory_->blend_from(position_, wanted);  // from the held rest posture, still
      origin_ = time;
    }
  } else if (request == MotionRequest::kStart) {
    next_ = wanted == before ? kCurrentMotion : wanted;  // the last start asked for wins
    if (next_ != kCurrentMotion) stopping_ = false;
  } else if (request == MotionRequest::kStop && !held_) {
    stopping_ = true;
    next_ = kCurrentMotion;
  }
  const bool was_cyclic = setpoints_.cyclic;
  MotionEvents events;
  if (held_) {
    hold_rest_posture();
    setpoints_.phase = 0;
  } else {
    const std::uint64_t cycle_before = setpoints_.cycle;
    trajectory_->sample(time - origin_, setpoints_);
    events.cycle_ended = was_cyclic && setpoints_.cycle != cycle_before;
    if (events.cycle_ended && stopping_) {
      stopping_ = false;
      held_ = true;
      // The phase and the cycle number stay the trajectory's for this tick (what the loop has
      // always reported at a stop), from the next tick on the phase is 0.
      hold_rest_posture();
    } else if (events.cycle_ended && next_ != kCurrentMotion) {
      // The blend starts where the cycle ended, a fraction of a tick ago.
      origin_ = time - setpoints_.phase * trajectory_->motion().period();
      trajectory_->blend_into(next_);
      next_ = kCurrentMotion;
      trajectory_->sample(time - origin_, setpoints_);
    }
  }
  events.cycle_started = setpoints_.cyclic && (!was_cyclic || events.cycle_ended);
  events.motion_started = setpoints_.cyclic && !was_cyclic;
  events.motion_changed = trajectory_->current() != before;
  return events;
}

void MotionSequencer::wait() noexcept {
  waiting_ = true;
  held_ = false;
  stopping_ = false;
  next_ = kCurrentMotion;
  std::fill(setpoints_.velocity.begin(), setpoints_.velocity.end(), 0.0);
  setpoints_.phase = 0;
  setpoints_.cyclic = false;
}

// The motion at phase 0, standing still.
void MotionSequencer::hold_rest_posture() noexcept {
  trajectory_->motion().sample(0.0, setpoints_.position, setpoints_.velocity);
  std::fill(setpoints_.velocity.begin(), setpoints_.velocity.end(), 0.0);
  setpoints_.cyclic = false;
}

}  // namespace jointd::motion
