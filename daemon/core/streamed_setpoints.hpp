// Set-points streamed from outside (docs/motions.md, "Streaming"): a non-cyclic mode of the 50 Hz
// task in which a client's desired positions (and velocities) of named joints take the motion
// sequencer's place. The control server's thread is the one writer: it asks for the mode
// (request) and publishes each checked sample as a whole frame through a triple buffer; the RT
// thread takes the newest frame at each trajectory tick without waiting. A stream that brings no
// sample for `timeout_s` holds its last posture at zero velocity (the position does not move) and
// says so in its status, until the next sample. A stream starts only from a motion that is
// stopped and held, or waits (with the drives armed), at the posture the joints are commanded;
// it ends on setpoints.stop, when the drives are no longer armed, or when a motion start takes
// over (then the motion settles from the streamed posture). As a last line behind the service's
// checks, the loop moves no joint's set-point faster than its velocity limit from one trajectory
// tick to the next (counted: a client sending faster than the loop takes its samples).
//
// Threads: request() and publish() from one thread at a time; status() and counters() from any;
// the rest is [RT]: no allocation, no lock, no exception.
#pragma once

#include <jointd/rt/seqlock.hpp>
#include <jointd/rt/triple_buffer.hpp>
#include <jointd/settings/fields.hpp>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <span>
#include <tuple>
#include <vector>

#include "core/cycle_statistics.hpp"
#include "motion/motion.hpp"

namespace jointd::core {

struct StreamSettings {
  double timeout_s = 0.2;
  // rad/s, one per joint (motion.limits: the limits motion files are checked against); empty:
  // none. Not a field of the section: motion.limits declares them.
  std::vector<double> velocity_limits;

  static constexpr auto fields() {
    using S = StreamSettings;
    return std::tuple{settings::number(
        "timeout_s", &S::timeout_s, 0.02, 60, "s",
        "a set-point stream without a new sample for this long holds its last posture at zero "
        "velocity, and says so (log, stats, the reply of its next message)")};
  }
};

struct StreamCounters {
  std::uint64_t messages = 0;
  std::uint64_t refused = 0;
  std::uint64_t samples = 0;
  std::uint64_t holds = 0;
  std::uint64_t slew_limited = 0;

  static constexpr auto fields() {
    using C = StreamCounters;
    return std::tuple{
        settings::counter("messages", &C::messages,
                          "setpoints.send messages received, answered or not"),
        settings::counter("refused", &C::refused,
                          "of them, refused: an unknown joint, a position outside its range, a "
                          "velocity beyond its limit, no stream"),
        settings::counter("samples", &C::samples,
                          "trajectory ticks that took a new streamed sample"),
        settings::counter("holds", &C::holds,
                          "times a stream went quiet for timeout_s and held its posture"),
        settings::counter("slew_limited", &C::slew_limited,
                          "joint samples the loop moved to at the velocity limit instead of at "
                          "once (samples sent faster than the loop takes them)"),
    };
  }
};

// One sample of a stream, as the loop takes it: every joint named since the stream started, at
// its newest value (the writer merges each message into the frame it publishes, so a frame the
// loop skips loses nothing).
struct StreamFrame {
  std::uint64_t session = 0;  // the setpoints.start it belongs to
  std::uint32_t named = 0;    // bit j: joint j has a value
  std::array<double, kMaxJoints> position{};
  std::array<double, kMaxJoints> velocity{};
};

enum class StreamState : std::uint8_t { kOff, kStreaming, kHolding };

// Why a start was refused, or why the stream ended.
enum class StreamEnd : std::uint8_t {
  kNone,
  kStopped,        // setpoints.stop
  kMotionBusy,     // a start while the cyclic motion runs or settles
  kDrives,         // the drives are not armed
  kMotionStarted,  // motion.start took over
};

struct StreamStatus {
  std::uint64_t request = 0;  // the newest request the loop served
  std::uint64_t session = 0;  // the stream's (or the last one's)
  StreamState state = StreamState::kOff;
  StreamEnd end = StreamEnd::kNone;
  double since_s = 0;                      // loop time at which `state` began
  std::array<double, kMaxJoints> entry{};  // rad: the posture the stream started at
};

class StreamedSetpoints {
 public:
  // `trajectory_period_s`: the loop's (ControlLoop::trajectory_period), which the stream's ticks
  // are counted in.
  StreamedSetpoints(std::size_t joints, StreamSettings settings, double trajectory_period_s);

  // Writer side. Asks the loop to enter the mode (a new session, numbered by the returned
  // request) or to leave it; status().request tells when the loop has served it.
  std::uint64_t request(bool on) noexcept;
  void publish(const StreamFrame& frame) noexcept { frames_.publish(frame); }

  StreamStatus status() const noexcept { return status_.load(); }
  // The loop's counters; messages and refused are the writer's to count.
  StreamCounters counters() const noexcept;
  const StreamSettings& settings() const noexcept { return settings_; }
  double velocity_limit(std::size_t joint) const noexcept { return limits_[joint]; }

  // [RT] What serve() found for this trajectory tick.
  enum class Change { kNone, kEnter, kLeft };
  // [RT] Serves a request, and ends the stream when it may not go on. `idle`: the motion is
  // held or waits; `motion_start`: a motion start is asked for at this tick. kEnter: call
  // enter() with the posture to start at.
  Change serve(bool armed, bool idle, bool motion_start, double time) noexcept;
  // [RT] Starts the stream at `posture`, standing still.
  void enter(std::span<const double> posture, double time) noexcept;
  // [RT] This tick's set-points: the newest sample, held after the timeout.
  const motion::Setpoints& advance(double time) noexcept;

  bool active() const noexcept { return state_ != StreamState::kOff; }
  const motion::Setpoints& setpoints() const noexcept { return setpoints_; }

 private:
  void set_state(StreamState state, StreamEnd end, double time) noexcept;

  StreamSettings settings_;
  double period_;  // s, the loop's trajectory period
  std::uint64_t timeout_ticks_;
  std::vector<double> limits_;  // rad/s
  rt::TripleBuffer<StreamFrame> frames_{StreamFrame{}};
  std::atomic<std::uint64_t> request_{0};  // number << 1 | on
  std::uint64_t next_request_ = 0;         // the writer's

  // RT state.
  std::vector<double> position_;
  std::vector<double> velocity_;
  motion::Setpoints setpoints_;
  StreamState state_ = StreamState::kOff;
  StreamStatus published_;
  std::uint64_t quiet_ticks_ = 0;
  rt::Seqlock<StreamStatus> status_;
  std::atomic<std::uint64_t> samples_{0};
  std::atomic<std::uint64_t> holds_{0};
  std::atomic<std::uint64_t> slew_limited_{0};
};

}  // namespace jointd::core
