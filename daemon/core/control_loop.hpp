// The real-time heart of jointd: one 250 Hz tick reads the HAL, runs the 50 Hz trajectory task on
// every fifth tick, runs each joint's velocity loop and writes the HAL. Everything here after
// prepare() is [RT]: no allocation, no locks, no I/O, no exceptions. What leaves the RT thread
// (telemetry rows, per-cycle RMS) goes through single-producer single-consumer rings.
//
// The trajectory tick is a pipeline of small parts, each in its own file: the motion sequencer
// (motion/motion_sequencer: start, stop at a cycle's end, hold) gives the setpoints; the
// supervisor's flags, the trajectory-rate stages and its guard give each joint's correction; the
// set-point law (core/setpoint_law) forms
//   q_cmd = clamp(q_des + c, joint range)        c = sum of the trajectory-rate controllers (FAM)
//   v_sp  = v_des + k_pos * (q_cmd - q_meas)     held for the five 250 Hz ticks that follow
// (a position servo gets q_cmd as its command instead); the cycle statistics
// (core/cycle_statistics) record each cycle. A joint back from a fault blends into the above
// (core/recovery_blend) over `recovery_blend_s`, learning frozen. A stop ramps the motor commands
// down (core/stop_ramp).
//
// A joint is driven only while its sample is valid, every value of its loop is finite
// (core/joint_faults) and the drives are armed; otherwise its command is zero (a servo holds its
// last valid target) and its learning is frozen, and when it is driven again — the drives armed
// by an operator too — its set-point starts where it is measured and blends into the motion.
// The operator's arming and disarming (request_drives) reach the HAL's request_arm() and
// request_disarm() through an atomic the tick reads. While the drives wait for an operator
// (disarmed — also a run started without arming them, motion.start on_request — or latched by a
// fault) the motion waits too, each joint holding where it is, until request_motion(true) with
// the drives armed.
#pragma once

#include <jointd/hal/backend.hpp>
#include <jointd/rt/spsc_ring.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <tuple>
#include <vector>

#include <jointd/rt/mailbox.hpp>
#include <jointd/rt/seqlock.hpp>
#include <jointd/settings/fields.hpp>

#include "balance/balance_estimator.hpp"
#include "core/balance_guard.hpp"
#include "core/controller_instance.hpp"
#include "core/correction_handover.hpp"
#include "core/cycle_statistics.hpp"
#include "core/gait_stabiliser.hpp"
#include "core/joint_faults.hpp"
#include "core/learning_supervisor.hpp"
#include "core/motion_tables.hpp"
#include "core/recovery_blend.hpp"
#include "core/stage_timing.hpp"
#include "core/stop_ramp.hpp"
#include "core/streamed_setpoints.hpp"
#include "motion/motion.hpp"
#include "motion/motion_sequencer.hpp"

namespace jointd::rt {
class LoopClock;
}

namespace jointd::core {

// Joint-loop ticks per trajectory tick: the 50 Hz task on the 250 Hz loop of GuRoo's boards.
inline constexpr std::uint32_t kTrajectoryDivider = 5;

struct JointStack {
  hal::JointInfo info;
  double position_gain = 0;
  std::vector<std::unique_ptr<ControllerInstance>> trajectory_stages;  // 50 Hz, in stack order
  std::unique_ptr<ControllerInstance> velocity_stage;                  // 250 Hz; none for servos
};

// A joint at a telemetry row: the motion's set-point, the measured position, the position the
// set-point law commanded (clamped to the range, through the recovery blend: what the joint's
// loop aimed at), the learned correction (rad), and the actuator's command (V for a DC motor,
// rad for a servo).
struct JointSample {
  double desired = 0;
  double measured = 0;
  double correction = 0;
  double command = 0;
  double commanded = 0;
};

// The one naming of a JointSample's values, in the telemetry CSV (`<joint>.<name>_rad`, the
// command `<joint>.command`) and the live view's /jointd/joints (`<name>`); error = desired -
// measured.
inline constexpr std::array<const char*, 6> kJointSampleNames{
    "desired", "measured", "error", "correction", "command", "commanded"};
inline constexpr std::array<double, 6> joint_sample_values(const JointSample& s) noexcept {
  return {s.desired, s.measured, s.desired - s.measured, s.correction, s.command, s.commanded};
}

// The feet the loop reads (Backend::feet()): GuRoo has two; a backend with more is refused.
inline constexpr std::size_t kMaxFeet = balance::kMaxFeet;

struct TelemetryRow {
  std::uint64_t tick = 0;
  double time = 0;
  double phase = 0;
  hal::BaseState base;  // the body as the HAL read it this tick (for the live view's pose)
  std::uint32_t joint_count = 0;
  std::array<JointSample, kMaxJoints> joints{};
  std::uint32_t foot_count = 0;  // Backend::feet()'s, in its order
  std::array<hal::FootState, kMaxFeet> feet{};
  // The balance at the row's tick (valid only with a balance estimate that could tell).
  bool balance_valid = false;
  balance::Point cop;  // m, in the ground frame under the pelvis (balance/balance_estimator.hpp)
  double margin = 0;   // m
  // The support polygon's vertices in the same frame, counter-clockwise (with balance_valid).
  std::uint32_t support_count = 0;
  std::array<balance::Point, balance::kMaxSupportPoints> support{};
  // A walking gait's plan at the row's tick, in the same frame (the stabiliser's, for the live
  // view): valid only while walking.
  bool walking = false;
  motion::GaitPoint plan;
};

struct LoopCounters {
  std::uint64_t ticks = 0;
  std::uint64_t telemetry_dropped = 0;
  std::uint64_t cycles_dropped = 0;
  std::uint64_t invalid_joint_samples = 0;
  std::uint64_t non_finite_faults = 0;

  static constexpr auto fields() {
    using C = LoopCounters;
    return std::tuple{
        settings::counter("ticks", &C::ticks,
                          "joint-loop ticks executed (periods skipped after overruns are the "
                          "clock's missed_periods)"),
        settings::counter("telemetry_dropped", &C::telemetry_dropped,
                          "telemetry rows lost because the ring to the main thread was full"),
        settings::counter("cycles_dropped", &C::cycles_dropped,
                          "cycle records lost because the ring to the main thread was full"),
        settings::counter("invalid_joint_samples", &C::invalid_joint_samples,
                          "trajectory ticks in which at least one joint's sample was invalid"),
        settings::counter("non_finite_faults", &C::non_finite_faults,
                          "times a joint's loop met a value that is not a number (measurement, "
                          "set-point, correction, controller output): its command went to zero "
                          "(a servo held), its learning froze until every value was finite"),
    };
  }
};

class ControlLoop {
 public:
  struct Options {
    std::uint32_t trajectory_divider = kTrajectoryDivider;
    double duration_s = 0;              // stop by itself after this much time; 0 = never
    double stop_ramp_s = 0.2;           // commands ramp to zero over this on a stop
    double recovery_blend_s = 0.5;      // a joint back from a fault blends into its motion
    std::uint32_t telemetry_every = 1;  // trajectory ticks per telemetry row; 0 = none
    SupervisorSettings supervisor;
    BalanceGuardSettings balance_guard;  // acts only with the supervisor and a balance estimate
    StabiliserSettings stabiliser;       // a gait motion's, with a balance estimate
    StreamSettings stream;
    StageTimingSettings stage_timing;  // measured only: the loop does the same without it

    // The trajectory task's period (s) on a joint loop of `joint_period_s`: the divider's joint
    // periods. The one place it is worked out: the trajectory-rate controllers, the telemetry
    // rate and the streamed set-points all take it from here.
    double trajectory_period(double joint_period_s) const noexcept {
      return joint_period_s * trajectory_divider;
    }
  };

  // Work a non-RT thread hands to the RT thread through mailbox(): Request.target is
  // table_target() of the joint, the stage (index in the joint's trajectory stages) and the
  // motion whose table it is (core/motion_tables.hpp). Completion.status 0 = done.
  enum RequestKind : std::uint32_t {
    kExportState = 1,  // payload: state_size() bytes to fill
    kImportState = 2,  // payload: the blob, then kErrorTextSize bytes for the refusal's reason
    kResetState = 3,
  };
  static constexpr std::size_t kErrorTextSize = 256;
  static constexpr std::uint32_t table_target(std::size_t joint, std::size_t stage,
                                              std::size_t motion) noexcept {
    return static_cast<std::uint32_t>((motion << 16) | (joint << 8) | stage);
  }

  ControlLoop(hal::Backend& backend, std::vector<JointStack> joints,
              std::unique_ptr<motion::Trajectory> trajectory, const Options& options);
  ~ControlLoop();

  // Off-RT, before prepare(): estimate the balance every tick from the backend's feet (the
  // estimator built for backend().feet() and joints() in their order).
  void attach_balance(std::unique_ptr<balance::BalanceEstimator> estimator);
  // Off-RT: read the posture the robot is in, start the trajectory there, activate controllers.
  void prepare();
  // [RT] Runs ticks until the duration has passed or a stop has ramped down.
  void run(rt::LoopClock& clock, const std::stop_token& stop) noexcept;
  // [RT] One 250 Hz tick; exposed for tests.
  void tick() noexcept;

  // Any thread (a signal handler too): ramp down and finish.
  void request_stop() noexcept { stop_requested_.store(true, std::memory_order_relaxed); }
  // Any thread: start the cyclic motion again from its rest posture, or finish the current cycle
  // and hold the rest posture.
  void request_motion(bool run) noexcept {
    motion_request_.store(encode(run ? motion::MotionRequest::kStart : motion::MotionRequest::kStop,
                                 motion::kCurrentMotion),
                          std::memory_order_relaxed);
  }
  // Any thread: start motion `motion` of the trajectory's library: from the held or waiting
  // posture, or after the current cycle, blending out of it (motion/motion_sequencer.hpp).
  void request_motion_start(std::size_t motion) noexcept {
    motion_request_.store(encode(motion::MotionRequest::kStart, motion), std::memory_order_relaxed);
  }
  // Any thread: request_motion(false), saying which start it cancels, if any: one asked for and
  // not taken yet, or a switch waiting for the end of the current cycle.
  std::optional<std::size_t> request_motion_stop() noexcept {
    const std::uint64_t replaced = motion_request_.exchange(
        encode(motion::MotionRequest::kStop, motion::kCurrentMotion), std::memory_order_relaxed);
    const std::uint64_t index = replaced >> 8;
    if (static_cast<motion::MotionRequest>(replaced & 0xff) == motion::MotionRequest::kStart &&
        index > 0) {
      return static_cast<std::size_t>(index - 1);
    }
    const std::size_t pending = pending_switch_.load(std::memory_order_relaxed);
    if (pending != motion::kCurrentMotion) return pending;
    return std::nullopt;
  }
  // Any thread: the index of the motion that runs, or ran last.
  std::size_t current_motion() const noexcept {
    return current_motion_.load(std::memory_order_relaxed);
  }
  bool motion_running() const noexcept { return motion_running_.load(std::memory_order_relaxed); }
  // Any thread: whether the motion waits for a start (and the drives, maybe, for an operator).
  bool motion_waiting() const noexcept { return motion_waiting_.load(std::memory_order_relaxed); }
  // Any thread: arm or disarm the drives; the next tick asks the HAL (request_arm/request_disarm).
  void request_drives(bool arm) noexcept {
    drives_request_.store(arm ? DrivesRequest::kArm : DrivesRequest::kDisarm,
                          std::memory_order_relaxed);
  }
  // Any thread: the drives as the HAL told the last tick.
  hal::Drives drives() const noexcept { return drives_published_.load(std::memory_order_relaxed); }
  // The main thread: each joint's onsets of a non-finite value and its returns.
  rt::SpscRing<JointFaultEvent, 256>& joint_fault_events() noexcept { return faults_.events(); }
  rt::Mailbox& mailbox() noexcept { return mailbox_; }
  // [RT] What serving a mailbox request does (0 done); also, off-RT, the way to do the same
  // before the RT thread runs or after the loop finished, when nobody else touches the learners.
  std::int32_t carry_out(const rt::Request& request) noexcept;
  // Bytes a switch of motion copies on the RT thread (every learner's table out and in).
  std::size_t table_switch_bytes() const noexcept { return tables_.switch_bytes(); }
  // Set-points streamed from outside: the control server's thread writes, the trajectory tick
  // reads (core/streamed_setpoints.hpp).
  StreamedSetpoints& stream() noexcept { return stream_; }
  const StreamedSetpoints& stream() const noexcept { return stream_; }
  LearningSupervisor& supervisor() noexcept { return *supervisor_; }
  const LearningSupervisor& supervisor() const noexcept { return *supervisor_; }
  StabiliserCounters stabiliser_counters() const noexcept { return stabiliser_.counters(); }
  BalanceGuardCounters balance_guard_counters() const noexcept {
    return balance_guard_->counters();
  }
  // Any thread: the per-joint RMS (rad) of the last completed cycle.
  double last_cycle_rms(std::size_t joint) const noexcept {
    return last_cycle_rms_[joint].load(std::memory_order_relaxed);
  }
  // Any thread: the balance of the last completed cycle (measured_s 0 without an estimate).
  CycleBalance last_cycle_balance() const noexcept { return last_cycle_balance_.load(); }
  CycleGait last_cycle_gait() const noexcept { return last_cycle_gait_.load(); }
  bool balance_estimated() const noexcept { return balance_ != nullptr; }
  // Any thread: each board's health as of the last trajectory tick.
  std::size_t board_count() const noexcept { return board_health_.size(); }
  hal::BoardHealth board_health(std::size_t board) const noexcept {
    return published_health_[board].load();
  }
  bool finished() const noexcept { return finished_.load(std::memory_order_acquire); }
  // Off-RT, after run() returned: deactivate the controllers.
  void shut_down();

  rt::SpscRing<TelemetryRow, 1024>& telemetry() noexcept { return *telemetry_; }
  rt::SpscRing<CycleRecord, 256>& cycles() noexcept { return *cycles_; }
  LoopCounters counters() const noexcept;
  // Any thread: where each tick's time went (core/stage_timing.hpp).
  const StageTiming& stage_timing() const noexcept { return timing_; }
  double time() const noexcept { return current_time_.load(std::memory_order_relaxed); }
  double period() const noexcept { return period_; }
  // The trajectory task's period (s) of this loop (Options::trajectory_period).
  double trajectory_period() const noexcept { return options_.trajectory_period(period_); }
  const std::vector<JointStack>& joints() const noexcept { return joints_; }
  std::vector<JointStack>& joints() noexcept { return joints_; }
  const motion::Trajectory& trajectory() const noexcept { return *trajectory_; }
  const hal::Backend& backend() const noexcept { return backend_; }

 private:
  enum class DrivesRequest : int { kNone, kArm, kDisarm };
  // A motion request and its motion in one word: the request in the low byte, the motion + 1
  // (0 for the current one) above.
  static std::uint64_t encode(motion::MotionRequest request, std::size_t motion) noexcept {
    const std::uint64_t index = motion == motion::kCurrentMotion ? 0 : motion + 1;
    return (index << 8) | static_cast<std::uint64_t>(request);
  }

  void serve_drives_request() noexcept;
  void trajectory_tick(double time) noexcept;
  // The motion's part of a trajectory tick, for the parts after it.
  struct MotionStep {
    const motion::Setpoints& setpoints;
    motion::MotionEvents events;
    std::size_t motion_before;  // the motion that ran before this tick
  };
  MotionStep advance_motion(double time) noexcept;
  void supervise(const MotionStep& step, double time) noexcept;
  void command_joints(const MotionStep& step, double time) noexcept;
  // What every joint's command of one trajectory tick shares, worked out once for all of them.
  struct TickInputs {
    const motion::Setpoints& setpoints;
    double motion_period_s;  // 0 while the motion is not cyclic
    double tilt;             // rad, the body's larger of |roll| and |pitch|; 0 unmeasured
    bool streamed;           // set-points from outside: no correction, nothing learns
  };
  void serve_stream(double time, bool armed, bool motion_start) noexcept;
  void command_joint(std::size_t joint, const TickInputs& inputs, double time) noexcept;
  void run_trajectory_stages(std::size_t joint, NonFinite& found) noexcept;
  void command_output(std::size_t joint, double commanded, double feedforward, bool valid,
                      bool held) noexcept;
  void close_cycle(double time) noexcept;
  void run_velocity_loops(double time) noexcept;
  void record_balance() noexcept;
  void publish_board_health() noexcept;
  void push_telemetry(double time) noexcept;
  void serve_mailbox() noexcept;

  hal::Backend& backend_;
  std::vector<JointStack> joints_;
  std::unique_ptr<motion::Trajectory> trajectory_;
  Options options_;
  double period_;
  StageTiming timing_;
  // Each joint's controllers' slots in timing_: its trajectory stages', its velocity stage's.
  std::vector<std::vector<TimingSlot>> trajectory_slots_;
  std::vector<TimingSlot> velocity_slots_;

  // Preallocated RT state.
  std::vector<hal::JointState> joint_states_;
  std::vector<hal::BoardHealth> board_health_;
  std::vector<hal::FootState> foot_states_;
  hal::StateFrame frame_;
  std::vector<double> commands_;
  std::vector<double> commanded_positions_;  // q_cmd of the last trajectory tick, per joint
  std::vector<jointd_joint_signals> signals_;
  motion::MotionSequencer sequencer_;
  StreamedSetpoints stream_;
  std::vector<double> stream_entry_;
  RecoveryBlend recovery_;
  CycleStatistics statistics_;
  StopRamp stop_ramp_;
  JointFaults faults_;
  std::unique_ptr<LearningSupervisor> supervisor_;
  std::unique_ptr<balance::BalanceEstimator> balance_;
  std::unique_ptr<BalanceGuard> balance_guard_;
  MotionTables tables_;
  GaitStabiliser stabiliser_;
  CorrectionHandover handover_;
  hal::Drives drives_ = hal::Drives::kDisarmed;  // as the HAL told this tick

  std::uint64_t tick_ = 0;
  std::uint64_t trajectory_ticks_ = 0;
  std::uint64_t last_trajectory_slot_ = ~std::uint64_t{0};

  std::atomic<bool> stop_requested_{false};
  std::atomic<bool> finished_{false};
  std::atomic<double> current_time_{0};
  std::atomic<std::uint64_t> ticks_done_{0};
  std::atomic<std::uint64_t> telemetry_dropped_{0};
  std::atomic<std::uint64_t> cycles_dropped_{0};
  std::atomic<std::uint64_t> invalid_samples_{0};
  std::atomic<std::uint64_t> motion_request_{0};  // encode()
  std::atomic<std::size_t> current_motion_{0};
  std::atomic<std::size_t> pending_switch_{motion::kCurrentMotion};
  std::atomic<bool> motion_running_{false};
  std::atomic<bool> motion_waiting_{false};
  std::atomic<DrivesRequest> drives_request_{DrivesRequest::kNone};
  std::atomic<hal::Drives> drives_published_{hal::Drives::kDisarmed};
  std::array<std::atomic<double>, kMaxJoints> last_cycle_rms_{};
  rt::Seqlock<CycleBalance> last_cycle_balance_;
  rt::Seqlock<CycleGait> last_cycle_gait_;
  std::unique_ptr<rt::Seqlock<hal::BoardHealth>[]> published_health_;
  rt::Mailbox mailbox_;

  // On the heap, allocated once: the telemetry ring alone is about 1 MB.
  std::unique_ptr<rt::SpscRing<TelemetryRow, 1024>> telemetry_;
  std::unique_ptr<rt::SpscRing<CycleRecord, 256>> cycles_;
};

}  // namespace jointd::core
