// What the control socket's services share: how long a caller waits for the RT thread, the
// refusal once the loop has stopped, and a joint's stages.
#pragma once

#include <chrono>
#include <vector>

#include "control/json_rpc.hpp"
#include "core/control_loop.hpp"

namespace jointd::service {

// A parameter is taken at the stage's next tick (at most 20 ms at 50 Hz), a learner operation at
// the next joint-loop tick (a table's export for a save too); this covers an overrunning loop with
// a wide margin and still answers a stuck one.
inline constexpr std::chrono::seconds kRtTimeout{2};

inline void refuse_if_stopped(const core::ControlLoop& loop) {
  if (loop.finished()) {
    throw control::RpcError(control::kUnavailable,
                            "the control loop has stopped; the daemon is shutting down");
  }
}

// A joint's learning as the socket names it: "on", "frozen" or "off".
inline const char* learning_mode(const core::LearningSupervisor& supervisor, std::size_t joint) {
  if (supervisor.bypassed(joint)) return "off";
  return supervisor.enabled(joint) ? "on" : "frozen";
}

// A joint's controllers in stack order: its trajectory stages, then its velocity stage.
inline std::vector<core::ControllerInstance*> stages_of(const core::JointStack& stack) {
  std::vector<core::ControllerInstance*> stages;
  for (const auto& stage : stack.trajectory_stages) stages.push_back(stage.get());
  if (stack.velocity_stage) stages.push_back(stack.velocity_stage.get());
  return stages;
}

}  // namespace jointd::service
