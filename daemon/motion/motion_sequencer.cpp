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
    restart_waits_ = wanted == before;  // the held motion: once it has stood long enough, below
    if (!restart_waits_) restart(time, wanted);
  } else if (request == MotionRequest::kStop && held_) {
    restart_waits_ = false;
  } else if (request == MotionRequest::kStart) {
    next_ = wanted == before ? kCurrentMotion : wanted;  // the last start asked for wins
    if (next_ != kCurrentMotion) stopping_ = false;
  } else if (request == MotionRequest::kStop && !held_) {
    stopping_ = !leaving_;  // the lead-out ends in the hold by itself
    next_ = kCurrentMotion;
  }
  if (restart_waits_ && time - held_since_ >= trajectory_->motion().restart_standing_s()) {
    restart_waits_ = false;
    restart(time, before);
  }
  const bool was_cyclic = setpoints_.cyclic;
  MotionEvents events;
  if (held_) {
    hold_rest_posture();
    setpoints_.phase = 0;
  } else if (leaving_) {
    setpoints_.phase = 0;
    play_lead_out(time);
  } else {
    events.cycle_ended = run_trajectory(time, was_cyclic);
  }
  events.cycle_started = setpoints_.cyclic && (!was_cyclic || events.cycle_ended);
  events.motion_started = setpoints_.cyclic && !was_cyclic;
  events.motion_changed = trajectory_->current() != before;
  return events;
}

// A start from the held rest posture: of the held motion, or a blend into `wanted`.
void MotionSequencer::restart(double time, std::size_t wanted) noexcept {
  held_ = false;
  if (wanted == trajectory_->current()) {
    // Resume at phase 0 of a new cycle 0, past a lead-in; a motion whose stop played its
    // lead-out stands in its rest posture, the lead-in's first: from the lead-in's start.
    const CyclicMotion& current = trajectory_->motion();
    origin_ =
        time - trajectory_->settle_time() - (current.lead_out_s() > 0 ? 0.0 : current.lead_in_s());
  } else {
    trajectory_->blend_from(position_, wanted);  // from the held rest posture, still
    origin_ = time;
  }
}

void MotionSequencer::hold_from(double time) noexcept {
  held_ = true;
  held_since_ = time;
}

// The trajectory's setpoints at `time`, and at the end of a cycle the stop or switch waiting for
// it; whether a cycle ended.
bool MotionSequencer::run_trajectory(double time, bool was_cyclic) noexcept {
  const std::uint64_t cycle_before = setpoints_.cycle;
  trajectory_->sample(time - origin_, setpoints_);
  const bool cycle_ended = was_cyclic && setpoints_.cycle != cycle_before;
  const bool leaves = stopping_ || next_ != kCurrentMotion;
  if (cycle_ended && leaves && trajectory_->motion().lead_out_s() > 0) {
    // The lead-out starts where the cycle ended, a fraction of a tick ago; the phase and the
    // cycle number stay the trajectory's for this tick, as at a stop.
    stopping_ = false;
    leaving_ = true;
    origin_ = time - setpoints_.phase * trajectory_->motion().period();
    play_lead_out(time);
  } else if (cycle_ended && stopping_) {
    stopping_ = false;
    hold_from(time);
    // The phase and the cycle number stay the trajectory's for this tick (what the loop has
    // always reported at a stop), from the next tick on the phase is 0.
    hold_rest_posture();
  } else if (cycle_ended && next_ != kCurrentMotion) {
    // The blend starts where the cycle ended, a fraction of a tick ago.
    origin_ = time - setpoints_.phase * trajectory_->motion().period();
    trajectory_->blend_into(next_);
    next_ = kCurrentMotion;
    trajectory_->sample(time - origin_, setpoints_);
  }
  return cycle_ended;
}

// The lead-out `time - origin_` s in, not cyclic; at its end the rest posture held, or the blend
// into the motion a switch waits for.
void MotionSequencer::play_lead_out(double time) noexcept {
  const CyclicMotion& motion = trajectory_->motion();
  setpoints_.cyclic = false;
  setpoints_.lead_in = -1;
  setpoints_.lead_out = time - origin_;
  if (setpoints_.lead_out < motion.lead_out_s()) {
    motion.sample_lead_out(setpoints_.lead_out, setpoints_.position, setpoints_.velocity);
    return;
  }
  leaving_ = false;
  hold_rest_posture();
  if (next_ == kCurrentMotion) {
    hold_from(time);
    return;
  }
  trajectory_->blend_from(position_, next_);  // from the lead-out's end, still
  next_ = kCurrentMotion;
  origin_ = time;
  trajectory_->sample(0.0, setpoints_);
}

void MotionSequencer::wait() noexcept {
  waiting_ = true;
  held_ = false;
  restart_waits_ = false;
  stopping_ = false;
  leaving_ = false;
  next_ = kCurrentMotion;
  std::fill(setpoints_.velocity.begin(), setpoints_.velocity.end(), 0.0);
  setpoints_.phase = 0;
  setpoints_.cyclic = false;
  setpoints_.lead_in = -1;
  setpoints_.lead_out = -1;
}

// The motion at phase 0, or at its lead-out's end, standing still.
void MotionSequencer::hold_rest_posture() noexcept {
  const CyclicMotion& motion = trajectory_->motion();
  if (motion.lead_out_s() > 0) {
    motion.sample_lead_out(motion.lead_out_s(), setpoints_.position, setpoints_.velocity);
  } else {
    motion.sample(0.0, setpoints_.position, setpoints_.velocity);
  }
  std::fill(setpoints_.velocity.begin(), setpoints_.velocity.end(), 0.0);
  setpoints_.cyclic = false;
  setpoints_.lead_in = -1;
  setpoints_.lead_out = -1;
}

}  // namespace jointd::motion
