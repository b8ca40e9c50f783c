#include "service/drives_service.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <jointd/settings/spelling.hpp>

#include <algorithm>
#include <optional>

#include <chrono>
#include <string>

#include "service/service_support.hpp"

namespace jointd::service {

using namespace control;  // NOLINT(google-build-using-namespace)

std::string_view drives_name(hal::Drives drives) noexcept {
  switch (drives) {
    case hal::Drives::kDisarmed:
      return "disarmed";
    case hal::Drives::kArming:
      return "arming";
    case hal::Drives::kArmed:
      return "armed";
    case hal::Drives::kSafe:
      return "safe";
    case hal::Drives::kLatched:
      return "latched";
  }
  return "unknown";
}

void DrivesService::add_methods(Dispatcher& dispatcher) {
  const auto without_params = [](auto body) {
    return [body](const Params& params, Session&) -> Reply {
      params.allow_only({});
      return body();
    };
  };
  const Audit drives_audit = [](const Json&, const Json& result) {
    return fmt::format("drives {} requested: now {}", result.at("requested").get<std::string>(),
                       result.at("drives").get<std::string>());
  };
  // "motion start requested: wave (it was running)"; a stop names the start it cancelled.
  const Audit motion_audit = [](const Json&, const Json& result) {
    return fmt::format(
        "motion {} requested{} (it was {}){}", result.at("requested").get<std::string>(),
        result.contains("motion") ? ": " + result["motion"].get<std::string>() : "",
        result.at("motion_running").get<bool>() ? "running" : "stopped",
        result.contains("cancelled")
            ? "; the pending start of " + result["cancelled"].get<std::string>() + " cancelled"
            : "");
  };
  dispatcher.add({"drives.arm", "",
                  "arm the drives; the joints hold where they are (the motion waits for "
                  "motion.start if it was waiting)",
                  Access::kOperator, drives_audit},
                 without_params([this] { return drives_request(true); }));
  dispatcher.add({"drives.disarm", "",
                  "disarm the drives at once (motors off, servos limp); the motion waits for "
                  "drives.arm and motion.start",
                  Access::kOperator, drives_audit},
                 without_params([this] { return drives_request(false); }));
  dispatcher.add({"motion.start", "[name]",
                  "start a motion of the library (`name`; the config's motion.run without): a "
                  "waiting one from where the joints are (settle, then cycle), a stopped one from "
                  "its rest posture; while another runs, after its current cycle, blending out of "
                  "it into this one; the drives must be armed",
                  Access::kOperator, motion_audit},
                 [this](const Params& params, Session&) -> Reply {
                   params.allow_only({"name"});
                   return Reply(motion_start(params.optional_string("name")));
                 });
  dispatcher.add({"motion.list", "", "the motions of the library, the default and the current one",
                  Access::kReadOnly},
                 without_params([this] { return Reply(motion_list()); }));
  dispatcher.add({"motion.stop", "",
                  "finish the current cycle and hold the rest posture; a start still pending is "
                  "cancelled (the answer's `cancelled` names it)",
                  Access::kOperator, motion_audit},
                 without_params([this] { return Reply(motion_request(false, 0)); }));
}

Reply DrivesService::drives_request(bool arm) {
  refuse_if_stopped(loop_);
  const std::uint64_t asked_at = loop_.counters().ticks;
  loop_.request_drives(arm);
  const auto deadline = std::chrono::steady_clock::now() + kRtTimeout;
  return Reply::later([this, arm, asked_at, deadline]() -> std::optional<Json> {
    // The tick that took the request may have read the drives before it; the next one has not.
    const bool served = loop_.counters().ticks > asked_at + 1;
    const hal::Drives drives = loop_.drives();
    const auto answer = [&] {
      return Json{{"requested", arm ? "arm" : "disarm"},
                  {"drives", drives_name(drives)},
                  {"motion_waiting", loop_.motion_waiting()}};
    };
    const bool moving = drives == hal::Drives::kArmed || drives == hal::Drives::kArming;
    // Disarmed, the motion waits from the next trajectory tick on: the answer says both.
    if (served && (arm ? drives == hal::Drives::kArmed : !moving && loop_.motion_waiting())) {
      return answer();
    }
    if (served && arm && drives != hal::Drives::kArming) {
      throw RpcError(kRefused, fmt::format("the drives did not arm: they are {} (the backend's "
                                           "log says why)",
                                           drives_name(drives)));
    }
    if (loop_.finished()) throw RpcError(kUnavailable, "the control loop stopped meanwhile");
    if (std::chrono::steady_clock::now() >= deadline) {
      throw RpcError(kTimeout, fmt::format("the drives are still {} after {} s; stats tells when "
                                           "they are armed",
                                           drives_name(drives), kRtTimeout.count()));
    }
    return std::nullopt;
  });
}

Json DrivesService::motion_list() const {
  const motion::Trajectory& trajectory = loop_.trajectory();
  return Json{{"motions", trajectory.names()},
              {"default", trajectory.names()[trajectory.default_motion()]},
              {"current", trajectory.names()[loop_.current_motion()]},
              {"motion_running", loop_.motion_running()},
              {"motion_waiting", loop_.motion_waiting()}};
}

Json DrivesService::motion_start(const std::optional<std::string>& name) {
  const motion::Trajectory& trajectory = loop_.trajectory();
  const std::vector<std::string>& names = trajectory.names();
  std::size_t motion = trajectory.default_motion();
  if (name) {
    const auto found = std::find(names.begin(), names.end(), *name);
    if (found == names.end()) {
      throw RpcError(kInvalidParams,
                     fmt::format("no motion '{}' in the library{} (motions: {})", *name,
                                 settings::did_you_mean(*name, names), fmt::join(names, ", ")));
    }
    motion = static_cast<std::size_t>(found - names.begin());
  }
  Json answer = motion_request(true, motion);
  answer["motion"] = names[motion];
  return answer;
}

Json DrivesService::motion_request(bool run, std::size_t motion) {
  refuse_if_stopped(loop_);
  if (run && loop_.drives() != hal::Drives::kArmed) {
    throw RpcError(kRefused, fmt::format("the drives are {}: arm them first (drives.arm, "
                                         "jointctl arm)",
                                         drives_name(loop_.drives())));
  }
  std::optional<std::size_t> cancelled;
  if (run) {
    loop_.request_motion_start(motion);
  } else {
    cancelled = loop_.request_motion_stop();
  }
  Json answer{{"requested", run ? "start" : "stop"},
              {"motion_running", loop_.motion_running()},
              {"motion_waiting", loop_.motion_waiting()}};
  if (cancelled) answer["cancelled"] = loop_.trajectory().names()[*cancelled];
  return answer;
}

}  // namespace jointd::service
