#include "service/stream_service.hpp"

#include <fmt/format.h>

#include <chrono>
#include <cmath>
#include <optional>

#include "control/field_json.hpp"
#include "service/service_support.hpp"

namespace jointd::service {

using namespace control;  // NOLINT(google-build-using-namespace)

namespace {

const char* state_name(core::StreamState state) {
  switch (state) {
    case core::StreamState::kStreaming:
      return "streaming";
    case core::StreamState::kHolding:
      return "holding";
    case core::StreamState::kOff:
      break;
  }
  return "off";
}

// Why a start was refused or a stream ended, for a person.
const char* end_reason(core::StreamEnd end) {
  switch (end) {
    case core::StreamEnd::kStopped:
      return "setpoints.stop ended it";
    case core::StreamEnd::kMotionBusy:
      return "a cyclic motion runs or settles: stop it first (motion.stop) and start the stream "
             "once it holds its rest posture";
    case core::StreamEnd::kDrives:
      return "the drives are not armed (drives.arm)";
    case core::StreamEnd::kMotionStarted:
      return "motion.start took over";
    case core::StreamEnd::kNone:
      break;
  }
  return "it is off";
}

}  // namespace

StreamService::StreamService(core::ControlLoop& loop) : loop_(loop), stream_(loop.stream()) {}

void StreamService::add_methods(Dispatcher& dispatcher) {
  dispatcher.add({"setpoints.start", "",
                  "enter the set-point stream: the joints hold where they are commanded until "
                  "setpoints.send moves them; only from a stopped motion (or one that waits), "
                  "the drives armed; learning is off while it streams",
                  Access::kOperator,
                  [](const Json&, const Json& result) {
                    return fmt::format("set-point stream {} started",
                                       result.at("session").get<std::uint64_t>());
                  }},
                 [this](const Params& params, Session&) -> Reply {
                   params.allow_only({});
                   return start();
                 });
  dispatcher.add({"setpoints.send",
                  "joints",
                  "a sample of the stream: {joint: position (rad) or [position, velocity "
                  "(rad/s)]}, taken at the next trajectory tick; a notification (no id) for "
                  "streaming, counted, not logged call by call",
                  Access::kOperator,
                  {},
                  false},
                 [this](const Params& params, Session&) -> Reply { return send(params); });
  dispatcher.add(
      {"setpoints.stop", "",
       "leave the set-point stream: the joints hold the last streamed posture and the "
       "motion waits for motion.start, which settles from there",
       Access::kOperator,
       [](const Json&, const Json& result) {
         return fmt::format(
             "set-point stream {} stopped: {} messages, {} refused, {} holds",
             result.at("session").get<std::uint64_t>(), result.at("messages").get<std::uint64_t>(),
             result.at("refused").get<std::uint64_t>(), result.at("holds").get<std::uint64_t>());
       }},
      [this](const Params& params, Session&) -> Reply {
        params.allow_only({});
        return stop();
      });
}

Json StreamService::stats() const {
  const core::StreamStatus status = stream_.status();
  core::StreamCounters counters = stream_.counters();
  counters.messages = messages_.load(std::memory_order_relaxed);
  counters.refused = refused_.load(std::memory_order_relaxed);
  Json out{{"state", state_name(status.state)},
           {"session", status.session},
           {"since_s", status.since_s},
           {"timeout_s", stream_.settings().timeout_s}};
  if (status.state == core::StreamState::kOff && status.end != core::StreamEnd::kNone) {
    out["ended"] = end_reason(status.end);
  }
  add_fields(out, counters);
  return out;
}

std::vector<std::string> StreamService::events() {
  std::vector<std::string> lines;
  const core::StreamStatus status = stream_.status();
  const std::uint64_t holds = stream_.counters().holds;
  if (holds > holds_logged_) {
    lines.push_back(
        fmt::format("setpoints: stream {} brought no sample for {} s: holding the last "
                    "posture at zero velocity ({} holds)",
                    status.session, stream_.settings().timeout_s, holds));
    holds_logged_ = holds;
  }
  const bool unasked =
      status.end == core::StreamEnd::kDrives || status.end == core::StreamEnd::kMotionStarted;
  if (status.state == core::StreamState::kOff && unasked && status.session != end_logged_) {
    lines.push_back(fmt::format("setpoints: stream {} ended at {:.2f} s: {}", status.session,
                                status.since_s, end_reason(status.end)));
    end_logged_ = status.session;
  }
  return lines;
}

void StreamService::refuse(int code, const std::string& message, Json data) {
  refused_.fetch_add(1, std::memory_order_relaxed);
  ++session_refused_;
  throw RpcError(code, message, std::move(data));
}

std::optional<core::StreamStatus> StreamService::served(std::uint64_t number,
                                                        Deadline deadline) const {
  const core::StreamStatus status = stream_.status();
  if (status.request >= number) return status;
  if (loop_.finished()) throw RpcError(kUnavailable, "the control loop stopped meanwhile");
  if (std::chrono::steady_clock::now() >= deadline) {
    throw RpcError(kTimeout, fmt::format("the loop did not serve the set-point stream's request in "
                                         "{} s",
                                         kRtTimeout.count()));
  }
  return std::nullopt;
}

Reply StreamService::start() {
  refuse_if_stopped(loop_);
  const std::uint64_t number = stream_.request(true);
  const Deadline deadline = std::chrono::steady_clock::now() + kRtTimeout;
  return Reply::later([this, number, deadline]() -> std::optional<Json> {
    const std::optional<core::StreamStatus> served_status = served(number, deadline);
    if (!served_status) return std::nullopt;
    const core::StreamStatus& status = *served_status;
    if (status.state == core::StreamState::kOff) {
      throw RpcError(kRefused, fmt::format("no set-point stream: {}", end_reason(status.end)));
    }
    session_ = status.session;
    frame_ = core::StreamFrame{};
    frame_.session = session_;
    holds_answered_ = stream_.counters().holds;
    holds_at_start_ = holds_answered_;
    session_messages_ = 0;
    session_refused_ = 0;
    Json posture = Json::object();
    Json limits = Json::object();
    const auto& joints = loop_.joints();
    for (std::size_t j = 0; j < joints.size(); ++j) {
      frame_.position[j] = status.entry[j];
      posture[joints[j].info.name] = status.entry[j];
      limits[joints[j].info.name] = stream_.velocity_limit(j);
    }
    return Json{{"session", session_},
                {"posture_rad", std::move(posture)},
                {"velocity_limit_rad_s", std::move(limits)},
                {"period_s", loop_.trajectory_period()},
                {"timeout_s", stream_.settings().timeout_s}};
  });
}

Json StreamService::send(const Params& params) {
  messages_.fetch_add(1, std::memory_order_relaxed);
  ++session_messages_;
  const core::StreamStatus status = stream_.status();
  if (session_ == 0) refuse(kRefused, "no set-point stream: setpoints.start first");
  if (status.session != session_ || status.state == core::StreamState::kOff) {
    session_ = 0;
    refuse(kRefused, fmt::format("the set-point stream has ended: {}; setpoints.start again",
                                 end_reason(status.end)));
  }
  params.allow_only({"joints"});
  const Json& joints = params.required("joints");
  const char* shape = "joints: an object of joint name: position (rad) or [position, velocity]";
  if (!joints.is_object() || joints.empty()) refuse(kInvalidParams, shape);
  core::StreamFrame sample = frame_;
  const auto& stacks = loop_.joints();
  for (const auto& [name, value] : joints.items()) {
    std::size_t j = 0;
    while (j < stacks.size() && stacks[j].info.name != name) ++j;
    if (j == stacks.size()) {
      std::string known;
      for (const auto& stack : stacks) known += (known.empty() ? "" : ", ") + stack.info.name;
      refuse(kInvalidParams, fmt::format("no joint \"{}\" (joints: {})", name, known));
    }
    const bool pair =
        value.is_array() && value.size() == 2 && value[0].is_number() && value[1].is_number();
    if (!value.is_number() && !pair) refuse(kInvalidParams, fmt::format("{}: {}", name, shape));
    const double q = pair ? value[0].get<double>() : value.get<double>();
    const double v = pair ? value[1].get<double>() : 0.0;
    check_sample(j, name, q, v);
    sample.position[j] = q;
    sample.velocity[j] = v;
    sample.named |= std::uint32_t{1} << j;
  }
  stream_.publish(sample);
  frame_ = sample;
  const std::uint64_t holds = stream_.counters().holds;
  Json answer{{"session", session_},
              {"state", state_name(status.state)},
              {"held", holds > holds_answered_}};
  if (holds > holds_answered_) {
    answer["holds"] = holds;
    answer["note"] = fmt::format(
        "no sample for {} s: the loop held the last posture at zero "
        "velocity; this sample moves it on",
        stream_.settings().timeout_s);
  }
  holds_answered_ = holds;
  return answer;
}

// A joint's sample against its range, its velocity limit, and the velocity its step from the last
// sample within one trajectory tick would take.
void StreamService::check_sample(std::size_t j, const std::string& name, double q, double v) {
  const hal::JointInfo& info = loop_.joints()[j].info;
  const double period = loop_.trajectory_period();
  const double limit = stream_.velocity_limit(j);
  if (q < info.position_min || q > info.position_max) {
    refuse(kRefused,
           fmt::format("{}: {:.4f} rad is outside its range [{:.4f}, {:.4f}] rad "
                       "(hal.joints[].range)",
                       name, q, info.position_min, info.position_max),
           Json{{"joint", name}, {"limit", "range"}});
  }
  if (std::abs(v) > limit) {
    refuse(kRefused,
           fmt::format("{}: {:.3f} rad/s is beyond its velocity limit of {:.3f} rad/s "
                       "(motion.limits)",
                       name, v, limit),
           Json{{"joint", name}, {"limit", "velocity"}});
  }
  // The loop takes one sample a trajectory tick: the set-point moves this far within one.
  const double rate = std::abs(q - frame_.position[j]) / period;
  if (rate > limit * (1 + 1e-9)) {
    refuse(kRefused,
           fmt::format("{}: {:.4f} rad from its last sample within one trajectory tick "
                       "({} s) is {:.3f} rad/s, beyond its velocity limit of {:.3f} rad/s "
                       "(motion.limits)",
                       name, q - frame_.position[j], period, rate, limit),
           Json{{"joint", name}, {"limit", "velocity"}});
  }
}

Reply StreamService::stop() {
  refuse_if_stopped(loop_);
  const std::uint64_t number = stream_.request(false);
  const Deadline deadline = std::chrono::steady_clock::now() + kRtTimeout;
  return Reply::later([this, number, deadline]() -> std::optional<Json> {
    const std::optional<core::StreamStatus> status = served(number, deadline);
    if (!status) return std::nullopt;
    const bool was = session_ != 0;
    session_ = 0;
    return Json{{"stopped", was},
                {"session", status->session},
                {"messages", session_messages_},
                {"refused", session_refused_},
                {"holds", stream_.counters().holds - holds_at_start_}};
  });
}

}  // namespace jointd::service
