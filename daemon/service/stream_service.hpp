// Set-points streamed from outside, over the control socket (docs/control-socket.md; the mode in
// docs/motions.md, "Streaming"): setpoints.start enters the mode, setpoints.send brings a sample
// of named joints' positions (rad) and velocities (rad/s), setpoints.stop leaves it; `stats`
// shows it under "setpoints". Every sample is checked whole before anything is published: each
// joint's range (hal.joints[].range), its velocity and the distance from its last sample within
// one trajectory tick against its velocity limit (motion.limits); a refusal names the joint and
// the limit. The start and the stop are audited; the sends, up to 50 a second, are counted.
//
// One thread calls the methods (the control server's), the single writer of the loop's stream;
// stats() and events() are for any other one.
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "control/dispatcher.hpp"
#include "core/control_loop.hpp"
#include "core/streamed_setpoints.hpp"

namespace jointd::service {

class StreamService {
 public:
  explicit StreamService(core::ControlLoop& loop);

  void add_methods(control::Dispatcher& dispatcher);
  control::Json stats() const;
  // The main thread, now and then: what happened to the stream since the last call that a person
  // should read in the log — a hold after the timeout, an end nobody asked for.
  std::vector<std::string> events();

 private:
  control::Reply start();
  control::Json send(const control::Params& params);
  // Refuses a sample of joint `j` (`name`) at `q` rad, `v` rad/s outside its limits.
  void check_sample(std::size_t j, const std::string& name, double q, double v);
  control::Reply stop();
  using Deadline = std::chrono::steady_clock::time_point;
  // The stream's status once the loop has served request `number`; nullopt until then, an
  // RpcError when the loop stopped or the deadline passed.
  std::optional<core::StreamStatus> served(std::uint64_t number, Deadline deadline) const;
  [[noreturn]] void refuse(int code, const std::string& message, control::Json data = nullptr);

  core::ControlLoop& loop_;
  core::StreamedSetpoints& stream_;
  // The server thread's.
  std::uint64_t session_ = 0;  // 0: no stream
  core::StreamFrame frame_;    // every joint named in the session, at its newest value
  std::uint64_t holds_answered_ = 0;
  std::uint64_t holds_at_start_ = 0;
  std::uint64_t session_messages_ = 0;
  std::uint64_t session_refused_ = 0;
  std::atomic<std::uint64_t> messages_{0};
  std::atomic<std::uint64_t> refused_{0};
  // The main thread's (events()).
  std::uint64_t holds_logged_ = 0;
  std::uint64_t end_logged_ = 0;  // the session whose end was told
};

}  // namespace jointd::service
