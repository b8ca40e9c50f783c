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
  frame_.joints = joint_states_;
  frame_.boards = board_health_;
  commands_.assign(n, 0.0);
  desired_position_.assign(n, 0.0);
  desired_velocity_.assign(n, 0.0);
  setpoints_.position = desired_position_;
  setpoints_.velocity = desired_velocity_;
  signals_.assign(n, jointd_joint_signals{});
  cycle_sum_sq_.assign(n, 0.0);
  cycle_max_abs_.assign(n, 0.0);
  ramp_ticks_ = std::max<std::uint64_t>(1, std::llround(options_.stop_ramp_s / period_));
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

void ControlLoop::run(rt::LoopClock& clock, std::stop_token stop) noexcept {
  clock.start();
  while (!finished()) {
    if (stop.stop_requested()) request_stop();
    tick();
    if (finished()) break;
    clock.wait_next_tick();
  }
}

void ControlLoop::tick() noexcept {
  const double time = static_cast<double>(tick_) * period_;
  backend_.read(frame_);
  if (tick_ % options_.trajectory_divider == 0) trajectory_tick(time);

  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const JointStack& joint = joints_[j];
    if (!joint.velocity_stage) continue;  // servo: commanded at the trajectory tick
    jointd_joint_signals& s = signals_[j];
    const hal::JointState& state = joint_states_[j];
    if (state.valid) {
      s.position_measured = state.position;
      s.velocity_measured = state.velocity;
      s.motor_current = state.current;
    }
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
  ticks_done_.store(tick_, std::memory_order_relaxed);
  current_time_.store(static_cast<double>(tick_) * period_, std::memory_order_relaxed);
  if (stopping_) {
    if (ramp_ticks_left_ == 0) finished_.store(true, std::memory_order_release);
    else --ramp_ticks_left_;
  }
}

void ControlLoop::trajectory_tick(double time) noexcept {
  trajectory_->sample(time, setpoints_);
  const double period = trajectory_->motion().period();
  const std::uint32_t flags = setpoints_.cyclic ? JOINTD_SIGNAL_MOTION_ACTIVE : 0u;
  bool all_valid = true;
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    JointStack& joint = joints_[j];
    jointd_joint_signals& s = signals_[j];
    const hal::JointState& state = joint_states_[j];
    all_valid = all_valid && state.valid;
    s.phase = setpoints_.phase;
    s.motion_period_s = setpoints_.cyclic ? period : 0.0;
    s.motion_cycle = setpoints_.cycle;
    s.flags = flags | (state.valid ? 0u : JOINTD_SIGNAL_LEARNING_FROZEN);
    s.position_desired = desired_position_[j];
    s.velocity_desired = desired_velocity_[j];
    if (state.valid) {
      s.position_measured = state.position;
      s.velocity_measured = state.velocity;
      s.motor_current = state.current;
    }
    s.position_correction = 0;
    for (auto& stage : joint.trajectory_stages) stage->update(s, trajectory_ticks_);
    const double commanded = std::clamp(s.position_desired + s.position_correction,
                                        joint.info.position_min, joint.info.position_max);
    if (joint.velocity_stage) {
      s.velocity_setpoint =
          s.velocity_desired + joint.position_gain * (commanded - s.position_measured);
    } else {
      commands_[j] = commanded;
    }
  }
  if (!all_valid) invalid_samples_.fetch_add(1, std::memory_order_relaxed);
  account_cycle(setpoints_, time);

  if (options_.telemetry_every != 0 && trajectory_ticks_ % options_.telemetry_every == 0) {
    TelemetryRow row;
    row.tick = tick_;
    row.time = time;
    row.phase = setpoints_.phase;
    row.joint_count = static_cast<std::uint32_t>(joints_.size());
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      const jointd_joint_signals& s = signals_[j];
      row.joints[j] = JointSample{s.position_desired, s.position_measured, s.position_correction,
                                  commands_[j]};
    }
    if (!telemetry_.try_push(row)) telemetry_dropped_.fetch_add(1, std::memory_order_relaxed);
  }
  ++trajectory_ticks_;
}

void ControlLoop::account_cycle(const motion::Setpoints& setpoints, double time) noexcept {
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
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const double error = signals_[j].position_desired - signals_[j].position_measured;
    cycle_sum_sq_[j] += error * error;
    cycle_max_abs_[j] = std::max(cycle_max_abs_[j], std::abs(error));
  }
  ++cycle_samples_;
  if (frame_.base.valid) {
    cycle_base_.max_tilt = std::max(
        {cycle_base_.max_tilt, std::abs(frame_.base.roll), std::abs(frame_.base.pitch)});
    cycle_base_.min_height = std::min(cycle_base_.min_height, frame_.base.height);
  }
}

}  // namespace jointd::core
