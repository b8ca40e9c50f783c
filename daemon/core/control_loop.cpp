#include "core/control_loop.hpp"

#include <jointd/rt/loop_clock.hpp>

#include "core/setpoint_law.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace jointd::core {

namespace {
const ControlLoop::Options& checked(const ControlLoop::Options& options, std::size_t joints,
                                    std::size_t feet) {
  if (joints > kMaxJoints) throw std::invalid_argument("jointd supports at most 32 joints");
  if (feet > kMaxFeet) throw std::invalid_argument("jointd supports at most 4 feet");
  if (options.trajectory_divider == 0) throw std::invalid_argument("trajectory divider is 0");
  return options;
}

// The stacks' timing in one walk, joint by joint (its trajectory stages, then its velocity stage):
// every controller plugin once with the number of its instances, every instance with its
// plugin's slot, and the slots each joint's stages record into.
struct TimedStacks {
  std::vector<TimedController> controllers;
  std::vector<TimedInstance> instances;
  std::vector<std::vector<TimingSlot>> trajectory_slots;
  std::vector<TimingSlot> velocity_slots;
};

TimedStacks timed_stacks(const std::vector<JointStack>& joints) {
  TimedStacks timed;
  timed.trajectory_slots.resize(joints.size());
  timed.velocity_slots.resize(joints.size());
  const auto slot_of = [&](const JointStack& joint, const ControllerInstance& stage) {
    const std::string name = stage.descriptor().name;
    auto found = std::find_if(timed.controllers.begin(), timed.controllers.end(),
                              [&](const TimedController& c) { return c.name == name; });
    if (found == timed.controllers.end()) {
      timed.controllers.push_back({name, stage.runs_in_joint_loop(), 0});
      found = timed.controllers.end() - 1;
    }
    ++found->instances;
    const auto controller = static_cast<std::size_t>(found - timed.controllers.begin());
    timed.instances.push_back({controller, joint.info.name});
    return TimingSlot{controller, timed.instances.size() - 1};
  };
  for (std::size_t j = 0; j < joints.size(); ++j) {
    for (const auto& stage : joints[j].trajectory_stages)
      timed.trajectory_slots[j].push_back(slot_of(joints[j], *stage));
    if (joints[j].velocity_stage)
      timed.velocity_slots[j] = slot_of(joints[j], *joints[j].velocity_stage);
  }
  return timed;
}

std::vector<std::vector<ControllerInstance*>> trajectory_stages(std::vector<JointStack>& joints) {
  std::vector<std::vector<ControllerInstance*>> stages(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    for (auto& stage : joints[j].trajectory_stages) stages[j].push_back(stage.get());
  }
  return stages;
}
}  // namespace

ControlLoop::ControlLoop(hal::Backend& backend, std::vector<JointStack> joints,
                         std::unique_ptr<motion::Trajectory> trajectory, const Options& options)
    : backend_(backend),
      joints_(std::move(joints)),
      trajectory_(std::move(trajectory)),
      options_(checked(options, joints_.size(), backend.feet().size())),
      period_(backend.period()),
      timing_(options_.stage_timing, {}, {}),
      joint_states_(joints_.size()),
      board_health_(backend.board_count()),
      foot_states_(backend.feet().size()),
      commands_(joints_.size(), 0.0),
      commanded_positions_(joints_.size(), 0.0),
      signals_(joints_.size(), jointd_joint_signals{}),
      sequencer_(*trajectory_, joints_.size()),
      stream_(joints_.size(), options_.stream, trajectory_period()),
      stream_entry_(joints_.size(), 0.0),
      recovery_(joints_.size(),
                RecoveryBlend::ticks_for(options_.recovery_blend_s, trajectory_period())),
      statistics_(joints_.size()),
      stop_ramp_(options_.stop_ramp_s, options_.duration_s, period_),
      faults_(joints_.size()),
      tables_(trajectory_stages(joints_), trajectory_->motion_count()),
      stabiliser_(*trajectory_, options_.stabiliser, joints_.size()),
      handover_(joints_.size(),
                RecoveryBlend::ticks_for(trajectory_->settle_time(), trajectory_period())),
      published_health_(std::make_unique<rt::Seqlock<hal::BoardHealth>[]>(board_health_.size())),
      telemetry_(std::make_unique<rt::SpscRing<TelemetryRow, 1024>>()),
      cycles_(std::make_unique<rt::SpscRing<CycleRecord, 256>>()) {
  frame_.joints = joint_states_;
  frame_.boards = board_health_;
  frame_.feet = foot_states_;
  TimedStacks timed = timed_stacks(joints_);
  timing_ =
      StageTiming(options_.stage_timing, std::move(timed.controllers), std::move(timed.instances));
  trajectory_slots_ = std::move(timed.trajectory_slots);
  velocity_slots_ = std::move(timed.velocity_slots);
  std::vector<std::vector<ControllerInstance*>> learners(joints_.size());
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    for (auto& stage : joints_[j].trajectory_stages) {
      if (stage->learner() != nullptr) learners[j].push_back(stage.get());
    }
  }
  const bool learns =
      std::any_of(learners.begin(), learners.end(), [](const auto& l) { return !l.empty(); });
  supervisor_ = std::make_unique<LearningSupervisor>(std::move(learners), options_.supervisor);
  BalanceGuardSettings guard = options_.balance_guard;
  guard.enabled = guard.enabled && options_.supervisor.enabled && learns;
  balance_guard_ =
      std::make_unique<BalanceGuard>(*supervisor_, guard, options_.supervisor.warmup_cycles);
  current_motion_.store(trajectory_->current(), std::memory_order_relaxed);
  pending_switch_.store(sequencer_.pending_switch(), std::memory_order_relaxed);
}

ControlLoop::~ControlLoop() = default;

void ControlLoop::attach_balance(std::unique_ptr<balance::BalanceEstimator> estimator) {
  balance_ = std::move(estimator);
  if (balance_) balance_->measure_centre_of_mass(stabiliser_.uses_centre_of_mass());
}

void ControlLoop::prepare() {
  backend_.read(frame_);
  drives_ = backend_.drives();
  drives_published_.store(drives_, std::memory_order_relaxed);
  std::vector<double> start(joints_.size());
  for (std::size_t j = 0; j < joints_.size(); ++j) start[j] = joint_states_[j].position;
  trajectory_->set_start_posture(start);
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    // A servo holds where it is until the first trajectory tick commands it.
    commands_[j] = joints_[j].info.actuator == hal::ActuatorKind::kServo ? start[j] : 0.0;
    for (auto& stage : joints_[j].trajectory_stages) stage->activate();
    if (joints_[j].velocity_stage) joints_[j].velocity_stage->activate();
  }
  tables_.prepare();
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
                      invalid_samples_.load(std::memory_order_relaxed), faults_.onsets()};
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
  const StageTiming::Time tick_start = timing_.now();
  const double time = static_cast<double>(tick_) * period_;
  backend_.read(frame_);
  timing_.record(Stage::kRead, tick_start);
  serve_mailbox();
  serve_drives_request();
  const std::uint64_t slot = tick_ / options_.trajectory_divider;
  if (balance_) {
    const StageTiming::Time start = timing_.now();
    balance_->update(joint_states_, frame_.base, foot_states_);
    timing_.record(Stage::kBalance, start);
  }
  if (slot != last_trajectory_slot_) {
    last_trajectory_slot_ = slot;
    const StageTiming::Time start = timing_.now();
    trajectory_tick(time);
    timing_.record(Stage::kTrajectory, start);
  }
  record_balance();
  const StageTiming::Time velocity_start = timing_.now();
  run_velocity_loops(time);
  timing_.record(Stage::kVelocity, velocity_start);
  stop_ramp_.check(stop_requested_.load(std::memory_order_relaxed), time);
  if (stop_ramp_.ramping()) {
    // Motor commands fall linearly to zero; servos hold their last target.
    const double scale = stop_ramp_.scale();
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      if (joints_[j].velocity_stage) commands_[j] *= scale;
    }
  }
  const StageTiming::Time write_start = timing_.now();
  backend_.write(hal::CommandFrame{commands_});
  const StageTiming::Time advance_start = timing_.record(Stage::kWrite, write_start);
  backend_.advance();
  timing_.record(Stage::kAdvance, advance_start);

  ++tick_;
  ticks_done_.fetch_add(1, std::memory_order_relaxed);
  current_time_.store(static_cast<double>(tick_) * period_, std::memory_order_relaxed);
  if (stop_ramp_.advance()) finished_.store(true, std::memory_order_release);
  timing_.record(Stage::kTick, tick_start);
  timing_.close_tick();
}

void ControlLoop::serve_drives_request() noexcept {
  switch (drives_request_.exchange(DrivesRequest::kNone, std::memory_order_relaxed)) {
    case DrivesRequest::kArm:
      if (!stop_ramp_.ramping()) backend_.request_arm();  // a stopping run stays as it is
      break;
    case DrivesRequest::kDisarm:
      backend_.request_disarm();
      break;
    case DrivesRequest::kNone:
      break;
  }
  drives_ = backend_.drives();
  drives_published_.store(drives_, std::memory_order_relaxed);
}

namespace {
bool finite_state(const hal::JointState& state) noexcept {
  return all_finite(state.position, state.velocity) && std::isfinite(state.current);
}
}  // namespace

void ControlLoop::run_velocity_loops(double time) noexcept {
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const JointStack& joint = joints_[j];
    if (!joint.velocity_stage) continue;  // servo: commanded at the trajectory tick
    jointd_joint_signals& s = signals_[j];
    const hal::JointState& state = joint_states_[j];
    const bool finite = finite_state(state);
    if (!state.valid || !finite || drives_ != hal::Drives::kArmed ||
        faults_.trajectory_invalid(j)) {
      // Nothing drives the motor (its board is stale or safe, the drives are off, a value of its
      // loop is not a number), so the velocity loop pauses: its integral would wind up against a
      // motor that does not respond.
      commands_[j] = 0;
      faults_.set_joint_loop(j, state.valid && !finite ? NonFinite::kMeasurement : NonFinite::kNone,
                             time);
      continue;
    }
    s.position_measured = state.position;
    s.velocity_measured = state.velocity;
    s.motor_current = state.current;
    const StageTiming::Time start = timing_.now();
    joint.velocity_stage->update(s, tick_);
    timing_.add_controller(velocity_slots_[j], start);
    const double limit = joint.info.command_limit;
    const bool output_finite = std::isfinite(s.motor_command);
    commands_[j] = output_finite ? std::clamp(s.motor_command, -limit, limit) : 0;
    faults_.set_joint_loop(j, output_finite ? NonFinite::kNone : NonFinite::kMotorCommand, time);
  }
}

// Every tick, after the trajectory task opened or closed a cycle: the balance into the cycle's
// record while the motion is cyclic.
void ControlLoop::record_balance() noexcept {
  if (!balance_ || !sequencer_.setpoints().cyclic) return;
  statistics_.accumulate_balance(balance_->sample(), period_, balance_->settings().near_edge_m,
                                 stabiliser_.plan());
}

// The 50 Hz task: the motion's setpoints, the cycle they belong to, each joint's command.
void ControlLoop::trajectory_tick(double time) noexcept {
  const StageTiming::Time motion_start = timing_.now();
  const MotionStep step = advance_motion(time);
  const StageTiming::Time supervisor_start = timing_.record(Stage::kMotion, motion_start);
  supervise(step, time);
  timing_.record(Stage::kSupervisor, supervisor_start);
  command_joints(step, time);
  publish_board_health();
  push_telemetry(time);
  ++trajectory_ticks_;
}

// The motion's part of the tick: the operator's request taken, the stream served, the sequencer
// advanced.
ControlLoop::MotionStep ControlLoop::advance_motion(double time) noexcept {
  const bool armed = drives_ == hal::Drives::kArmed;
  if ((drives_ == hal::Drives::kDisarmed || drives_ == hal::Drives::kLatched) &&
      !sequencer_.waiting()) {
    // Only an operator arms again: the motion waits with them, the joints where they will be.
    if (sequencer_.setpoints().cyclic) statistics_.discard();
    sequencer_.wait();
  }
  const std::uint64_t asked = motion_request_.exchange(0, std::memory_order_relaxed);
  auto request = static_cast<motion::MotionRequest>(asked & 0xff);
  const std::uint64_t index = asked >> 8;
  const std::size_t motion = index == 0 || index > trajectory_->motion_count()
                                 ? motion::kCurrentMotion
                                 : static_cast<std::size_t>(index - 1);
  // A waiting motion starts only with the drives armed; a start before is dropped, not kept.
  if (sequencer_.waiting() && !armed) request = motion::MotionRequest::kNone;
  const std::size_t motion_before = trajectory_->current();
  serve_stream(time, armed, request == motion::MotionRequest::kStart);
  const motion::MotionEvents events = sequencer_.advance(time, request, motion);
  current_motion_.store(trajectory_->current(), std::memory_order_relaxed);
  // What request_motion_stop() says it cancels: a switch taken here that waits for the cycle end.
  pending_switch_.store(sequencer_.pending_switch(), std::memory_order_relaxed);
  motion_waiting_.store(sequencer_.waiting() && !stream_.active(), std::memory_order_relaxed);
  return {stream_.active() ? stream_.advance(time) : sequencer_.setpoints(), events, motion_before};
}

// The cycles' part: the cycle ended closed, the next begun, the supervisor and the balance guard
// told.
void ControlLoop::supervise(const MotionStep& step, double time) noexcept {
  const motion::Setpoints& setpoints = step.setpoints;
  // Closed before the learning stages run, so a checkpoint keeps the table that produced the
  // cycle just ended, not the one a cycle-wise learner (ILC) derives from it at this very tick.
  if (step.events.cycle_ended) close_cycle(time);
  if (step.events.cycle_started) {
    statistics_.begin(setpoints.cycle, frame_.base,
                      static_cast<std::uint32_t>(trajectory_->current()));
  }
  if (step.events.motion_started) {
    supervisor_->motion_started();
    balance_guard_->motion_started();
  }
  supervisor_->stamp(time, tick_, setpoints.cycle);
  if (setpoints.cyclic && balance_) balance_guard_->tick(balance_->sample(), trajectory_period());
}

// The joints' part: the stabiliser's shift, each joint's command, the learners handed over to a
// new motion's tables, the cycle's statistics.
void ControlLoop::command_joints(const MotionStep& step, double time) noexcept {
  const motion::Setpoints& setpoints = step.setpoints;
  // The stabiliser is timed with the trajectory task as a whole (Stage::kTrajectory).
  stabiliser_.tick(trajectory_->current(), setpoints,
                   balance_ && !stream_.active() ? &balance_->sample() : nullptr,
                   trajectory_period());
  stabiliser_.correct_hold(trajectory_->current(), setpoints, joint_states_, sequencer_.held(),
                           sequencer_.waiting() || stream_.active(), trajectory_period());
  if (setpoints.cyclic && stabiliser_.plan() != nullptr) {
    statistics_.accumulate_gait(*stabiliser_.plan());
  }
  motion_running_.store(setpoints.cyclic, std::memory_order_relaxed);

  const TickInputs inputs{
      setpoints, setpoints.cyclic ? trajectory_->motion().period() : 0.0,
      frame_.base.valid ? std::max(std::abs(frame_.base.roll), std::abs(frame_.base.pitch)) : 0.0,
      stream_.active()};
  bool all_valid = true;
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    all_valid = all_valid && joint_states_[j].valid;
    command_joint(j, inputs, time);
  }
  // The learners take the new motion's tables once this tick's stages have run: a cycle-wise
  // learner (ILC) has folded the cycle just ended into the motion it belongs to, and the blend
  // into the new motion runs on the new motion's table, as a settle does.
  handover_.advance();
  if (step.events.motion_changed) {
    tables_.switch_motion(step.motion_before, trajectory_->current());
    handover_.start(signals_);  // the correction fades from this tick's over the blend
  }
  if (setpoints.cyclic) statistics_.accumulate(signals_, frame_.base);
  if (!all_valid) invalid_samples_.fetch_add(1, std::memory_order_relaxed);
}

// Set-points from outside start, end or go on before the sequencer advances: the sequencer waits
// under a stream, and a motion start after one settles from the streamed posture.
void ControlLoop::serve_stream(double time, bool armed, bool motion_start) noexcept {
  const bool idle = sequencer_.held() || sequencer_.waiting();
  switch (stream_.serve(armed, idle, motion_start, time)) {
    case StreamedSetpoints::Change::kEnter:
      // Where the joints are commanded, without the correction the stream leaves out: no step.
      for (std::size_t j = 0; j < joints_.size(); ++j) {
        stream_entry_[j] = commanded_position(signals_[j].position_desired,
                                              signals_[j].position_correction, joints_[j].info);
      }
      stream_.enter(stream_entry_, time);
      sequencer_.wait();
      break;
    case StreamedSetpoints::Change::kLeft:
      sequencer_.wait();
      for (std::size_t j = 0; j < joints_.size(); ++j) {
        sequencer_.follow(j, stream_.setpoints().position[j]);
      }
      break;
    case StreamedSetpoints::Change::kNone:
      break;
  }
}

// One joint's trajectory tick: supervisor flags, trajectory-rate stages, guard, recovery blend,
// then q_cmd for a servo or v_sp for the velocity loop — when the joint is driven.
void ControlLoop::command_joint(std::size_t j, const TickInputs& inputs, double time) noexcept {
  const motion::Setpoints& setpoints = inputs.setpoints;
  const JointStack& joint = joints_[j];
  jointd_joint_signals& s = signals_[j];
  const hal::JointState& state = joint_states_[j];
  const bool armed = drives_ == hal::Drives::kArmed;
  const bool measured = state.valid && finite_state(state);
  // With the drives off the motion's held posture is where the joint is: arming holds it there,
  // also for a joint first seen valid in the tick the drives armed (a board latched till then).
  if (measured && (!armed || recovery_.lost(j))) sequencer_.follow(j, state.position);
  const bool desired = all_finite(setpoints.position[j], setpoints.velocity[j]);
  NonFinite found = state.valid && !measured ? NonFinite::kMeasurement
                    : desired                ? NonFinite::kNone
                                             : NonFinite::kDesired;
  const bool driven = measured && armed && desired && !faults_.joint_loop_invalid(j);
  s.phase = setpoints.phase;
  s.motion_period_s = inputs.motion_period_s;
  s.motion_cycle = setpoints.cycle;
  const bool blending = recovery_.observe(j, driven, state.position);
  s.flags = (setpoints.cyclic ? JOINTD_SIGNAL_MOTION_ACTIVE : 0u) | supervisor_->flags(j) |
            (driven && !blending && !faults_.invalid(j) && !inputs.streamed
                 ? 0u
                 : JOINTD_SIGNAL_LEARNING_FROZEN);
  if (setpoints.cyclic && (s.flags & JOINTD_SIGNAL_LEARNING_FROZEN) != 0) {
    statistics_.mark_frozen(j);
  }
  if (desired) {
    s.position_desired = setpoints.position[j];
    if (stabiliser_.active()) s.position_desired += stabiliser_.change(j);
    s.velocity_desired = setpoints.velocity[j];
  }
  if (measured) {
    s.position_measured = state.position;
    s.velocity_measured = state.velocity;
    s.motor_current = state.current;
  }
  run_trajectory_stages(j, found);
  faults_.set_trajectory(j, found, time);
  const bool valid = driven && found == NonFinite::kNone;
  if (!valid) recovery_.lose(j);  // when it is driven again, it blends in from where it is
  if (inputs.streamed || supervisor_->bypassed(j) ||
      (setpoints.cyclic &&
       supervisor_->guard(j, s.position_desired - s.position_measured, inputs.tilt))) {
    s.position_correction = 0;
  }
  double commanded = commanded_position(s.position_desired, s.position_correction, joint.info);
  double feedforward = s.velocity_desired;
  if (blending) recovery_.apply(j, commanded, feedforward);
  commanded_positions_[j] = commanded;
  command_output(j, commanded, feedforward, valid, measured && !armed);
}

// The joint's trajectory-rate stages on its signals, each timed; a correction that is not a
// number is none, and `found` says so unless something before it was not a number either.
void ControlLoop::run_trajectory_stages(std::size_t j, NonFinite& found) noexcept {
  const JointStack& joint = joints_[j];
  jointd_joint_signals& s = signals_[j];
  s.position_correction = 0;
  // Parameters are acknowledged with the joint-loop tick: one time base for every stage.
  for (std::size_t k = 0; k < joint.trajectory_stages.size(); ++k) {
    const StageTiming::Time start = timing_.now();
    joint.trajectory_stages[k]->update(s, tick_);
    timing_.add_controller(trajectory_slots_[j][k], start);
  }
  if (!std::isfinite(s.position_correction)) {
    if (found == NonFinite::kNone) found = NonFinite::kCorrection;
    s.position_correction = 0;
  }
  s.position_correction = handover_.apply(j, s.position_correction);
}

// What the joint's q_cmd becomes: a servo's target, or the velocity loop's set-point.
// `valid`: the joint is driven with every value finite; `held`: measured with the drives off.
void ControlLoop::command_output(std::size_t j, double commanded, double feedforward, bool valid,
                                 bool held) noexcept {
  const JointStack& joint = joints_[j];
  jointd_joint_signals& s = signals_[j];
  if (!joint.velocity_stage) {
    // A servo holds its last valid target; with the drives off, where it is, so arming holds it.
    if (valid) {
      commands_[j] = commanded;
    } else if (held) {
      commands_[j] = joint_states_[j].position;
    }
  } else if (valid) {
    s.velocity_setpoint =
        velocity_setpoint(feedforward, joint.position_gain, commanded, s.position_measured);
  } else {
    // The set-point the loop finds when the joint is driven again, before the next trajectory
    // tick starts the blend, is to hold still.
    s.velocity_setpoint = 0;
  }
}

void ControlLoop::close_cycle(double time) noexcept {
  CycleRecord record;
  if (!statistics_.close(time, frame_.base, record)) return;
  supervisor_->stamp(time, tick_, record.cycle);
  balance_guard_->cycle_finished(record.balance);
  std::uint32_t saturated_ticks = 0;
  double asked = 0;
  if (stabiliser_.take_saturation(saturated_ticks, asked)) {
    supervisor_->stabiliser_saturated(asked, stabiliser_.limit(), saturated_ticks);
  }
  supervisor_->cycle_finished(record.rms.data(), joints_.size());
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    last_cycle_rms_[j].store(record.rms[j], std::memory_order_relaxed);
  }
  last_cycle_balance_.store(record.balance);
  last_cycle_gait_.store(record.gait);
  if (!cycles_->try_push(record)) cycles_dropped_.fetch_add(1, std::memory_order_relaxed);
}

void ControlLoop::publish_board_health() noexcept {
  for (std::size_t b = 0; b < board_health_.size(); ++b) {
    published_health_[b].store(board_health_[b]);
  }
}

void ControlLoop::push_telemetry(double time) noexcept {
  if (options_.telemetry_every == 0 || trajectory_ticks_ % options_.telemetry_every != 0) return;
  TelemetryRow row;
  row.tick = tick_;
  row.time = time;
  row.phase = sequencer_.setpoints().phase;
  row.base = frame_.base;
  row.joint_count = static_cast<std::uint32_t>(joints_.size());
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const jointd_joint_signals& s = signals_[j];
    row.joints[j] = JointSample{s.position_desired, s.position_measured, s.position_correction,
                                commands_[j], commanded_positions_[j]};
  }
  row.foot_count = static_cast<std::uint32_t>(foot_states_.size());
  std::copy(foot_states_.begin(), foot_states_.end(), row.feet.begin());
  if (balance_ && balance_->sample().valid) {
    row.balance_valid = true;
    row.cop = balance_->sample().cop;
    row.margin = balance_->sample().margin;
    const auto vertices = balance_->support().vertices();
    row.support_count = static_cast<std::uint32_t>(std::min(vertices.size(), row.support.size()));
    std::copy_n(vertices.begin(), row.support_count, row.support.begin());
  }
  if (const motion::GaitPoint* plan = stabiliser_.plan()) {
    row.walking = true;
    row.plan = *plan;
  }
  if (!telemetry_->try_push(row)) telemetry_dropped_.fetch_add(1, std::memory_order_relaxed);
}

}  // namespace jointd::core

namespace jointd::core {

void ControlLoop::serve_mailbox() noexcept {
  const rt::Request* request = mailbox_.pending();
  if (request == nullptr) return;
  mailbox_.complete(carry_out(*request), tick_);
}

std::int32_t ControlLoop::carry_out(const rt::Request& request) noexcept {
  const std::size_t motion = request.target >> 16;
  const std::size_t joint = (request.target >> 8) & 0xff;
  const std::size_t stage = request.target & 0xff;
  const std::size_t current = trajectory_->current();
  const std::span<std::byte> payload = request.payload;
  switch (request.kind) {
    case kExportState:
      return tables_.export_table(joint, stage, motion, current, payload);
    case kImportState:
      if (payload.size() <= kErrorTextSize) return -1;
      return tables_.import_table(
          joint, stage, motion, current, payload.first(payload.size() - kErrorTextSize),
          std::span(reinterpret_cast<char*>(payload.data() + payload.size() - kErrorTextSize),
                    kErrorTextSize));
    case kResetState:
      return tables_.reset_table(joint, stage, motion, current);
    default:
      return -1;
  }
}

}  // namespace jointd::core
