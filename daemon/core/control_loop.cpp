#include "core/control_loop.hpp"

#include <jointd/rt/loop_clock.hpp>

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace jointd::core {

ControlLoop::ControlLoop(hal::Backend& backend, std::vector<JointStack> joints,
                         std::unique_ptr<motion::Trajectory> trajectory, const Options& options)
    : backend_(backend),
      joints_(std::move(joints)),
      trajectory_(std::move(trajectory)),
      options_(options),
      period_(backend.period()) {
  const std::size_t n = joints_.size();
  if (n > kMaxJoints) throw std::invalid_argument("jointd supports at most 32 joints");
  if (options_.trajectory_divider == 0) throw std::invalid_argument("trajectory divider is 0");
  joint_states_.resize(n);
  board_health_.resize(backend.board_count());
  published_health_ = std::make_unique<rt::Seqlock<hal::BoardHealth>[]>(board_health_.size());
  frame_.joints = joint_states_;
  frame_.boards = board_health_;
  commands_.assign(n, 0.0);
  desired_position_.assign(n, 0.0);
  desired_velocity_.assign(n, 0.0);
  setpoints_.position = desired_position_;
  setpoints_.velocity = desired_velocity_;
  signals_.assign(n, jointd_joint_signals{});
  lost_.assign(n, 0);
  blend_from_.assign(n, 0.0);
  blend_left_.assign(n, 0);
  blend_ticks_ = static_cast<std::uint32_t>(
      std::llround(options_.recovery_blend_s / (period_ * options_.trajectory_divider)));
  cycle_sum_sq_.assign(n, 0.0);
  cycle_max_abs_.assign(n, 0.0);
  ramp_ticks_ = std::max<std::uint64_t>(1, std::llround(options_.stop_ramp_s / period_));
  std::vector<std::vector<ControllerInstance*>> learners(n);
  for (std::size_t j = 0; j < n; ++j) {
    for (auto& stage : joints_[j].trajectory_stages) {
      if (stage->learner() != nullptr) learners[j].push_back(stage.get());
    }
  }
  supervisor_ = std::make_unique<LearningSupervisor>(std::move(learners), options_.supervisor);
}

ControlLoop::~ControlLoop() = default;

void ControlLoop::prepare() {
  backend_.read(frame_);
  std::vector<double> start(joints_.size());
  for (std::size_t j = 0; j < joints_.size(); ++j) start[j] = joint_states_[j].position;
  trajectory_->set_start_posture(start);
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    // A servo holds where it is until the first trajectory tick commands it.
    commands_[j] = joints_[j].info.actuator == hal::ActuatorKind::kServo ? start[j] : 0.0;
    for (auto& stage : joints_[j].trajectory_stages) stage->activate();
    if (joints_[j].velocity_stage) joints_[j].velocity_stage->activate();
  }
}

void ControlLoop::shut_down() {
  for (auto& joint : joints_) {
    for (auto& stage : joint.trajectory_stages) stage->deactivate();
    if (joint.velocity_stage) joint.velocity_stage->deactivate();
  }
}

LoopCounters ControlLoop::counters() const noexcept {
  return LoopCounters{ticks_done_.load(std::memory_order_relaxed),
                      telemetry_dropped_.load(std::memory_order_relaxed),
                      cycles_dropped_.load(std::memory_order_relaxed),
                      invalid_samples_.load(std::memory_order_relaxed)};
}

void ControlLoop::run(rt::LoopClock& clock, const std::stop_token& stop) noexcept {
  clock.start();
  while (!finished()) {
    if (stop.stop_requested()) request_stop();
    tick();
    if (finished()) break;
    // After an overrun the missed periods are skipped, not run back to back: time and the
    // motion's phase stay on the wall clock's grid.
    tick_ += clock.wait_next_tick() - 1;
  }
}

void ControlLoop::tick() noexcept {
  const double time = static_cast<double>(tick_) * period_;
  backend_.read(frame_);
  serve_mailbox();
  const std::uint64_t slot = tick_ / options_.trajectory_divider;
  if (slot != last_trajectory_slot_) {
    last_trajectory_slot_ = slot;
    trajectory_tick(time);
  }

  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const JointStack& joint = joints_[j];
    if (!joint.velocity_stage) continue;  // servo: commanded at the trajectory tick
    jointd_joint_signals& s = signals_[j];
    const hal::JointState& state = joint_states_[j];
    if (!state.valid) {
      // Its board is stale or in its safe state: nothing drives the motor, so the velocity loop
      // pauses (its integral would wind up against a motor that does not respond).
      commands_[j] = 0;
      continue;
    }
    s.position_measured = state.position;
    s.velocity_measured = state.velocity;
    s.motor_current = state.current;
    joint.velocity_stage->update(s, tick_);
    const double limit = joint.info.command_limit;
    commands_[j] = std::isfinite(s.motor_command) ? std::clamp(s.motor_command, -limit, limit) : 0;
  }

  if (!stopping_ && (stop_requested_.load(std::memory_order_relaxed) ||
                     (options_.duration_s > 0 && time + 0.5 * period_ >= options_.duration_s))) {
    stopping_ = true;
    ramp_ticks_left_ = ramp_ticks_;
  }
  if (stopping_) {
    // Motor commands fall linearly to zero; servos hold their last target.
    const double scale = static_cast<double>(ramp_ticks_left_) / static_cast<double>(ramp_ticks_);
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      if (joints_[j].velocity_stage) commands_[j] *= scale;
    }
  }
  backend_.write(hal::CommandFrame{commands_});
  backend_.advance();

  ++tick_;
  ticks_done_.fetch_add(1, std::memory_order_relaxed);
  current_time_.store(static_cast<double>(tick_) * period_, std::memory_order_relaxed);
  if (stopping_) {
    if (ramp_ticks_left_ == 0)
      finished_.store(true, std::memory_order_release);
    else
      --ramp_ticks_left_;
  }
}

void ControlLoop::update_motion_state(double time) noexcept {
  const int request = motion_request_.exchange(kMotionNone, std::memory_order_relaxed);
  if (request == kMotionStart && motion_held_) {
    motion_held_ = false;
    motion_origin_ = time - trajectory_->settle_time();  // resume at phase 0 of a new cycle 0
    in_cycle_ = false;
  } else if (request == kMotionStop && !motion_held_) {
    motion_stopping_ = true;
  }
  if (motion_held_) {
    // Holding the rest posture: the motion at phase 0, standing still.
    trajectory_->motion().sample(0.0, setpoints_.position, setpoints_.velocity);
    std::fill(setpoints_.velocity.begin(), setpoints_.velocity.end(), 0.0);
    setpoints_.phase = 0;
    setpoints_.cyclic = false;
  } else {
    const std::uint64_t cycle_before = setpoints_.cycle;
    const bool was_cyclic = setpoints_.cyclic;
    trajectory_->sample(time - motion_origin_, setpoints_);
    if (motion_stopping_ && was_cyclic && setpoints_.cycle != cycle_before) {
      motion_stopping_ = false;
      motion_held_ = true;
      close_ended_cycle(setpoints_, time);
      trajectory_->motion().sample(0.0, setpoints_.position, setpoints_.velocity);
      std::fill(setpoints_.velocity.begin(), setpoints_.velocity.end(), 0.0);
      setpoints_.cyclic = false;
      in_cycle_ = false;
    }
  }
  if (setpoints_.cyclic && !was_cyclic_) supervisor_->motion_started();
  was_cyclic_ = setpoints_.cyclic;
  motion_running_.store(setpoints_.cyclic, std::memory_order_relaxed);
}

void ControlLoop::trajectory_tick(double time) noexcept {
  update_motion_state(time);
  close_ended_cycle(setpoints_, time);
  const double period = trajectory_->motion().period();
  const std::uint32_t flags = setpoints_.cyclic ? JOINTD_SIGNAL_MOTION_ACTIVE : 0u;
  const double tilt =
      frame_.base.valid ? std::max(std::abs(frame_.base.roll), std::abs(frame_.base.pitch)) : 0.0;
  bool all_valid = true;
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    JointStack& joint = joints_[j];
    jointd_joint_signals& s = signals_[j];
    const hal::JointState& state = joint_states_[j];
    all_valid = all_valid && state.valid;
    s.phase = setpoints_.phase;
    s.motion_period_s = setpoints_.cyclic ? period : 0.0;
    s.motion_cycle = setpoints_.cycle;
    if (!state.valid) {
      lost_[j] = 1;
    } else if (lost_[j] != 0) {
      lost_[j] = 0;
      blend_from_[j] = state.position;
      blend_left_[j] = blend_ticks_;
    }
    const bool blending = blend_left_[j] > 0;
    s.flags = flags | supervisor_->flags(j) |
              (state.valid && !blending ? 0u : JOINTD_SIGNAL_LEARNING_FROZEN);
    if (setpoints_.cyclic && (s.flags & JOINTD_SIGNAL_LEARNING_FROZEN) != 0) {
      cycle_base_.learning_frozen |= 1u << j;
    }
    s.position_desired = desired_position_[j];
    s.velocity_desired = desired_velocity_[j];
    if (state.valid) {
      s.position_measured = state.position;
      s.velocity_measured = state.velocity;
      s.motor_current = state.current;
    }
    s.position_correction = 0;
    // Parameters are acknowledged with the joint-loop tick: one time base for every stage.
    for (auto& stage : joint.trajectory_stages) stage->update(s, tick_);
    if (supervisor_->bypassed(j) ||
        (setpoints_.cyclic &&
         supervisor_->guard(j, s.position_desired - s.position_measured, tilt))) {
      s.position_correction = 0;
    }
    double commanded = std::clamp(s.position_desired + s.position_correction,
                                  joint.info.position_min, joint.info.position_max);
    double feedforward = s.velocity_desired;
    if (blending) {
      const double progress = 1.0 - static_cast<double>(blend_left_[j]) / blend_ticks_;
      const double w = progress * progress * (3.0 - 2.0 * progress);
      commanded = blend_from_[j] + w * (commanded - blend_from_[j]);
      feedforward *= w;
      --blend_left_[j];
    }
    if (!joint.velocity_stage) {
      commands_[j] = commanded;
    } else if (state.valid) {
      s.velocity_setpoint = feedforward + joint.position_gain * (commanded - s.position_measured);
    } else {
      // Its measurement is stale: the setpoint the loop finds when the joint comes back, before the
      // next trajectory tick starts the blend, is to hold still.
      s.velocity_setpoint = 0;
    }
  }
  if (setpoints_.cyclic) accumulate_cycle();
  if (!all_valid) invalid_samples_.fetch_add(1, std::memory_order_relaxed);
  for (std::size_t b = 0; b < board_health_.size(); ++b) {
    published_health_[b].store(board_health_[b]);
  }

  if (options_.telemetry_every != 0 && trajectory_ticks_ % options_.telemetry_every == 0) {
    TelemetryRow row;
    row.tick = tick_;
    row.time = time;
    row.phase = setpoints_.phase;
    row.joint_count = static_cast<std::uint32_t>(joints_.size());
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      const jointd_joint_signals& s = signals_[j];
      row.joints[j] =
          JointSample{s.position_desired, s.position_measured, s.position_correction, commands_[j]};
    }
    if (!telemetry_.try_push(row)) telemetry_dropped_.fetch_add(1, std::memory_order_relaxed);
  }
  ++trajectory_ticks_;
}

// Runs before the learning stages, so a checkpoint keeps the table that produced the cycle just
// ended, not the one a cycle-wise learner (ILC) derives from it at this very tick.
void ControlLoop::close_ended_cycle(const motion::Setpoints& setpoints, double time) noexcept {
  if (!setpoints.cyclic) return;
  if (in_cycle_ && setpoints.cycle != current_cycle_ && cycle_samples_ > 0) {
    CycleRecord record = cycle_base_;
    record.cycle = current_cycle_;
    record.end_time = time;
    record.joint_count = static_cast<std::uint32_t>(joints_.size());
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      record.rms[j] = std::sqrt(cycle_sum_sq_[j] / cycle_samples_);
      record.max_abs[j] = cycle_max_abs_[j];
    }
    supervisor_->cycle_finished(record.rms.data(), joints_.size());
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      last_cycle_rms_[j].store(record.rms[j], std::memory_order_relaxed);
    }
    if (!cycles_.try_push(record)) cycles_dropped_.fetch_add(1, std::memory_order_relaxed);
    std::fill(cycle_sum_sq_.begin(), cycle_sum_sq_.end(), 0.0);
    std::fill(cycle_max_abs_.begin(), cycle_max_abs_.end(), 0.0);
    cycle_samples_ = 0;
  }
  if (!in_cycle_ || setpoints.cycle != current_cycle_) {
    cycle_base_ = CycleRecord{};
    cycle_base_.min_height = frame_.base.valid ? frame_.base.height : 0;
  }
  in_cycle_ = true;
  current_cycle_ = setpoints.cycle;
}

void ControlLoop::accumulate_cycle() noexcept {
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const double error = signals_[j].position_desired - signals_[j].position_measured;
    cycle_sum_sq_[j] += error * error;
    cycle_max_abs_[j] = std::max(cycle_max_abs_[j], std::abs(error));
  }
  ++cycle_samples_;
  if (frame_.base.valid) {
    cycle_base_.max_tilt =
        std::max({cycle_base_.max_tilt, std::abs(frame_.base.roll), std::abs(frame_.base.pitch)});
    cycle_base_.min_height = std::min(cycle_base_.min_height, frame_.base.height);
  }
}

}  // namespace jointd::core

namespace jointd::core {

void ControlLoop::serve_mailbox() noexcept {
  const rt::Request* request = mailbox_.pending();
  if (request == nullptr) return;
  const std::size_t joint = request->target / 256;
  const std::size_t stage = request->target % 256;
  ControllerInstance* instance = nullptr;
  if (joint < joints_.size() && stage < joints_[joint].trajectory_stages.size()) {
    instance = joints_[joint].trajectory_stages[stage].get();
  }
  const jointd_learner_ops* ops = instance != nullptr ? instance->learner() : nullptr;
  int status = -1;
  if (ops != nullptr) {
    const std::span<std::byte> payload = request->payload;
    switch (request->kind) {
      case kExportState:
        status = ops->export_state(instance->handle(), payload.data(), payload.size());
        break;
      case kImportState:
        if (payload.size() > kErrorTextSize) {
          const std::size_t blob = payload.size() - kErrorTextSize;
          status =
              ops->import_state(instance->handle(), payload.data(), blob,
                                reinterpret_cast<char*>(payload.data() + blob), kErrorTextSize);
        }
        break;
      case kResetState:
        ops->reset(instance->handle());
        status = 0;
        break;
      default:
        break;
    }
  }
  mailbox_.complete(status, tick_);
}

}  // namespace jointd::core
