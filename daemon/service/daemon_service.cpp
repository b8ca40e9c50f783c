#include "service/daemon_service.hpp"

#include <fmt/format.h>
#include <jointd/settings/fields.hpp>

#include <algorithm>
#include <chrono>
#include <memory>
#include <optional>

#include "control/field_json.hpp"
#include "loader/params.hpp"

namespace jointd::service {

// The methods speak the control protocol's vocabulary (Json, RpcError, its error codes).
using namespace control;  // NOLINT(google-build-using-namespace)

namespace {

// How long a caller waits for the RT thread: a parameter is taken at the stage's next tick (at
// most 20 ms at 50 Hz), a learner operation at the next joint-loop tick; this covers an
// overrunning loop with a wide margin and still answers a stuck one.
constexpr std::chrono::seconds kRtTimeout{2};

const char* actuator_name(hal::ActuatorKind kind) {
  return kind == hal::ActuatorKind::kServo ? "servo" : "dc_motor";
}

void refuse_if_stopped(const core::ControlLoop& loop) {
  if (loop.finished()) {
    throw RpcError(kUnavailable, "the control loop has stopped; the daemon is shutting down");
  }
}

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

}  // namespace

DaemonService::DaemonService(core::ControlLoop& loop, const rt::LoopClock& clock,
                             tables::LearnedTables& tables, JointGroups groups)
    : loop_(loop), clock_(clock), tables_(tables), groups_(std::move(groups)) {
  // What the config gave each controller: the bounds a runtime change may tighten, not loosen.
  for (std::size_t j = 0; j < loop_.joints().size(); ++j) {
    for (const core::ControllerInstance* stage : stages_of(j)) {
      configured_[stage].assign(stage->params().begin(), stage->params().end());
    }
  }
}

std::vector<core::ControllerInstance*> DaemonService::stages_of(std::size_t joint) const {
  const core::JointStack& stack = loop_.joints()[joint];
  std::vector<core::ControllerInstance*> stages;
  for (const auto& stage : stack.trajectory_stages) stages.push_back(stage.get());
  if (stack.velocity_stage) stages.push_back(stack.velocity_stage.get());
  return stages;
}

const std::vector<double>& DaemonService::configured(const core::ControllerInstance* stage) const {
  return configured_.at(stage);
}

DaemonService::Selection DaemonService::select(const Json* selector) const {
  const auto& joints = loop_.joints();
  Selection selection;
  if (selector == nullptr) throw RpcError(kInvalidParams, "missing parameter \"joints\"");
  std::vector<std::string> names;
  if (selector->is_string()) {
    names.push_back(selector->get<std::string>());
  } else if (selector->is_array() && !selector->empty()) {
    for (const Json& name : *selector) {
      if (!name.is_string()) {
        throw RpcError(kInvalidParams, "\"joints\" must list joint or group names (strings)");
      }
      names.push_back(name.get<std::string>());
    }
  } else {
    throw RpcError(kInvalidParams,
                   "\"joints\" must be a joint name, a group name, \"all\" or a list of names");
  }
  selection.text = joined(names);
  for (const std::string& name : names) {
    std::vector<std::size_t> add;
    if (name == "all" || name == "*") {
      for (std::size_t j = 0; j < joints.size(); ++j) add.push_back(j);
    } else if (const auto group = groups_.find(name); group != groups_.end()) {
      add = group->second;
    } else {
      const auto joint = std::find_if(joints.begin(), joints.end(), [&](const core::JointStack& s) {
        return s.info.name == name;
      });
      if (joint == joints.end()) {
        std::vector<std::string> known;
        known.reserve(joints.size());
        for (const auto& s : joints) known.push_back(s.info.name);
        std::vector<std::string> group_names;
        for (const auto& [group_name, members] : groups_) group_names.push_back(group_name);
        throw RpcError(
            kInvalidParams,
            fmt::format("no joint or group \"{}\" (joints: {}; groups: {})", name, joined(known),
                        group_names.empty() ? "none" : joined(group_names)));
      }
      add.push_back(static_cast<std::size_t>(joint - joints.begin()));
      selection.one_joint = names.size() == 1;
    }
    for (std::size_t j : add) {
      if (std::find(selection.joints.begin(), selection.joints.end(), j) ==
          selection.joints.end()) {
        selection.joints.push_back(j);
      }
    }
  }
  return selection;
}

std::vector<DaemonService::ParamRef> DaemonService::find_params(const Selection& selection,
                                                                std::string_view name) const {
  const std::size_t dot = name.find('.');
  const std::string_view controller = dot == std::string_view::npos ? "" : name.substr(0, dot);
  const std::string_view param = dot == std::string_view::npos ? name : name.substr(dot + 1);
  std::vector<ParamRef> found;
  for (std::size_t j : selection.joints) {
    std::vector<ParamRef> in_joint;
    std::vector<std::string> stack;
    for (core::ControllerInstance* stage : stages_of(j)) {
      const jointd_controller_descriptor& d = stage->descriptor();
      stack.push_back(d.name);
      if (!controller.empty() && controller != d.name) continue;
      if (const auto index = loader::find_param(d, param)) in_joint.push_back({j, stage, *index});
    }
    const std::string& joint = loop_.joints()[j].info.name;
    if (controller.empty() && in_joint.size() > 1) {
      throw RpcError(kInvalidParams,
                     fmt::format("joint {}: more than one controller declares \"{}\"; name it as "
                                 "CONTROLLER.{} ({})",
                                 joint, param, param, joined(stack)));
    }
    if (in_joint.empty() && selection.one_joint) {
      throw RpcError(kInvalidParams,
                     fmt::format("joint {} has no parameter \"{}\" (its stack: {})", joint, name,
                                 stack.empty() ? "empty" : joined(stack)));
    }
    found.insert(found.end(), in_joint.begin(), in_joint.end());
  }
  if (found.empty()) {
    throw RpcError(kInvalidParams,
                   fmt::format("none of the joints selected by \"{}\" has a parameter \"{}\"",
                               selection.text, name));
  }
  return found;
}

std::string DaemonService::learning_mode(std::size_t joint) const {
  core::LearningSupervisor& supervisor = loop_.supervisor();
  if (supervisor.bypassed(joint)) return "off";
  return supervisor.enabled(joint) ? "on" : "frozen";
}

Json DaemonService::describe(const ParamRef& ref, bool with_declaration) const {
  const jointd_controller_descriptor& d = ref.stage->descriptor();
  const jointd_param_decl& p = d.params[ref.index];
  const double value = ref.stage->params()[ref.index];
  Json entry{{"joint", loop_.joints()[ref.joint].info.name},
             {"controller", d.name},
             {"param", p.name},
             {"value", value},
             {"text", loader::format_param_value(p, value)},
             {"configured", configured(ref.stage)[ref.index]}};
  if (!with_declaration) return entry;
  entry["type"] = loader::param_type_name(p.type);
  entry["unit"] = p.unit;
  entry["min"] = p.min_value;
  entry["max"] = p.max_value;
  entry["default"] = p.default_value;
  entry["runtime"] = (p.flags & JOINTD_PARAM_RUNTIME) != 0u;
  entry["limit"] = (p.flags & JOINTD_PARAM_LIMIT) != 0u;
  entry["doc"] = p.doc;
  if (p.type == JOINTD_PARAM_ENUM) {
    Json choices = Json::array();
    for (const char* const* c = p.choices; *c != nullptr; ++c) choices.push_back(*c);
    entry["choices"] = std::move(choices);
  }
  return entry;
}

Json DaemonService::joints_list() const {
  Json joints = Json::array();
  const auto& stacks = loop_.joints();
  for (std::size_t j = 0; j < stacks.size(); ++j) {
    const hal::JointInfo& info = stacks[j].info;
    Json stack = Json::array();
    bool learns = false;
    for (const core::ControllerInstance* stage : stages_of(j)) {
      stack.push_back(stage->descriptor().name);
      learns = learns || stage->learner() != nullptr;
    }
    Json joint{{"name", info.name},
               {"actuator", actuator_name(info.actuator)},
               {"board", info.board},
               {"channel", info.channel},
               {"command_limit", info.command_limit},
               {"range_rad", {info.position_min, info.position_max}},
               {"stack", std::move(stack)}};
    if (learns) joint["learning"] = learning_mode(j);
    joints.push_back(std::move(joint));
  }
  Json groups = Json::object();
  for (const auto& [name, members] : groups_) {
    Json list = Json::array();
    for (std::size_t j : members) list.push_back(stacks[j].info.name);
    groups[name] = std::move(list);
  }
  return Json{{"joints", std::move(joints)}, {"groups", std::move(groups)}};
}

Json DaemonService::params_list(const Params& params) const {
  params.allow_only({"joints"});
  const Selection selection = select(params.find("joints"));
  Json list = Json::array();
  for (std::size_t j : selection.joints) {
    for (core::ControllerInstance* stage : stages_of(j)) {
      for (std::size_t i = 0; i < stage->descriptor().param_count; ++i) {
        list.push_back(describe({j, stage, i}, true));
      }
    }
  }
  return Json{{"params", std::move(list)}};
}

Json DaemonService::params_get(const Params& params) const {
  params.allow_only({"joints", "param"});
  const std::string name = params.string("param");
  Json list = Json::array();
  for (const ParamRef& ref : find_params(select(params.find("joints")), name)) {
    list.push_back(describe(ref, false));
  }
  return Json{{"params", std::move(list)}};
}

Reply DaemonService::params_set(const Params& params) {
  params.allow_only({"joints", "param", "value"});
  const std::string name = params.string("param");
  const Json& value = params.required("value");
  if (!value.is_number() && !value.is_boolean() && !value.is_string()) {
    throw RpcError(kInvalidParams, fmt::format("\"value\" must be a number, a bool or a string, "
                                               "not {}",
                                               value.type_name()));
  }
  const std::vector<ParamRef> refs = find_params(select(params.find("joints")), name);
  refuse_if_stopped(loop_);

  // Everything is checked before anything is published: a change applies to all or to none.
  struct Change {
    ParamRef ref;
    std::vector<double> values;
    double previous = 0;
  };
  std::vector<Change> changes;
  for (const ParamRef& ref : refs) {
    const jointd_controller_descriptor& d = ref.stage->descriptor();
    const jointd_param_decl& p = d.params[ref.index];
    Change change{ref,
                  {ref.stage->params().begin(), ref.stage->params().end()},
                  ref.stage->params()[ref.index]};
    const std::string& joint = loop_.joints()[ref.joint].info.name;
    const std::string problem =
        value.is_string() ? loader::set_param(d, change.values, p.name, value.get<std::string>(),
                                              loader::ParamChange::kWhileActive)
                          : loader::set_param(d, change.values, p.name,
                                              value.is_boolean() ? (value.get<bool>() ? 1.0 : 0.0)
                                                                 : value.get<double>(),
                                              loader::ParamChange::kWhileActive);
    if (!problem.empty()) {
      const bool not_runtime = (p.flags & JOINTD_PARAM_RUNTIME) == 0u;
      throw RpcError(not_runtime ? kNotPermitted : kInvalidParams,
                     fmt::format("joint {}: {}", joint, problem));
    }
    const double limit = configured(ref.stage)[ref.index];
    if ((p.flags & JOINTD_PARAM_LIMIT) != 0u && change.values[ref.index] > limit) {
      throw RpcError(kNotPermitted,
                     fmt::format("joint {}: {}.{}: {} would loosen the configured limit {}{}{}; a "
                                 "limit may only be tightened at runtime",
                                 joint, d.name, p.name, change.values[ref.index], limit,
                                 *p.unit == '\0' ? "" : " ", p.unit));
    }
    changes.push_back(std::move(change));
  }

  struct Published {
    core::ControllerInstance* stage;
    std::uint64_t generation;
    Json entry;
  };
  auto published = std::make_shared<std::vector<Published>>();
  for (Change& change : changes) {
    const std::uint64_t generation = change.ref.stage->publish_params(change.values);
    Json entry = describe(change.ref, false);
    entry["previous"] = change.previous;
    published->push_back({change.ref.stage, generation, std::move(entry)});
  }
  const auto deadline = std::chrono::steady_clock::now() + kRtTimeout;
  return Reply::later([this, published, deadline]() -> std::optional<Json> {
    bool all = true;
    for (Published& p : *published) {
      if (p.entry.contains("tick")) continue;
      const rt::Acknowledgement ack = p.stage->params_acknowledged();
      if (ack.generation >= p.generation) {
        p.entry["tick"] = ack.tick;
        p.entry["time_s"] = static_cast<double>(ack.tick) * loop_.period();
      } else {
        all = false;
      }
    }
    if (all) {
      Json list = Json::array();
      for (Published& p : *published) list.push_back(std::move(p.entry));
      return Json{{"changes", std::move(list)}};
    }
    if (loop_.finished()) {
      throw RpcError(kUnavailable, "the control loop stopped before the change took effect");
    }
    if (std::chrono::steady_clock::now() >= deadline) {
      throw RpcError(kTimeout, fmt::format("the RT thread did not take the change within {} s; it "
                                           "takes effect when it does",
                                           kRtTimeout.count()));
    }
    return std::nullopt;
  });
}

Json DaemonService::learning_set(const Params& params) {
  params.allow_only({"joints", "mode"});
  const std::string mode = params.string("mode");
  if (mode != "on" && mode != "frozen" && mode != "off") {
    throw RpcError(kInvalidParams,
                   fmt::format("\"mode\" must be on, frozen or off, not \"{}\"", mode));
  }
  const Selection selection = select(params.find("joints"));
  const std::vector<tables::LearnerRef> learners = find_learners(selection, nullptr);
  core::LearningSupervisor& supervisor = loop_.supervisor();
  Json list = Json::array();
  std::size_t last_joint = loop_.joints().size();
  for (const tables::LearnerRef& learner : learners) {
    if (learner.joint == last_joint) continue;  // one switch per joint, whatever its learners
    last_joint = learner.joint;
    supervisor.set_bypassed(learner.joint, mode == "off");
    supervisor.set_enabled(learner.joint, mode == "on");
    list.push_back(Json{{"joint", loop_.joints()[learner.joint].info.name}, {"mode", mode}});
  }
  return Json{{"joints", std::move(list)}};
}

std::vector<tables::LearnerRef> DaemonService::find_learners(const Selection& selection,
                                                             const std::string* controller) const {
  std::vector<tables::LearnerRef> found;
  for (const tables::LearnerRef& learner : tables_.gateway().learners()) {
    if (std::find(selection.joints.begin(), selection.joints.end(), learner.joint) ==
        selection.joints.end()) {
      continue;
    }
    const char* name = tables_.gateway().instance(learner).descriptor().name;
    if (controller == nullptr || *controller == name) found.push_back(learner);
  }
  if (found.empty()) {
    throw RpcError(kInvalidParams,
                   fmt::format("no learning controller{}{} on the joints selected by \"{}\"",
                               controller == nullptr ? "" : " named ",
                               controller == nullptr ? "" : *controller, selection.text));
  }
  return found;
}

Reply DaemonService::table_job(tables::LearnerCall::Kind kind, const Params& params) {
  using Kind = tables::LearnerCall::Kind;
  params.allow_only({"joints", "controller"});
  const Json all("all");
  const Json* selector = params.find("joints");
  const std::optional<std::string> controller = params.optional_string("controller");
  const Selection selection = select(selector == nullptr ? &all : selector);
  struct Job {
    std::vector<tables::LearnerRef> learners;
    std::vector<std::vector<std::byte>> blobs;  // the files to import
    std::size_t next = 0;
    std::unique_ptr<tables::LearnerCall> call;
    std::chrono::steady_clock::time_point deadline;
    Json done = Json::array();
  };
  auto job = std::make_shared<Job>();
  job->learners = find_learners(selection, controller ? &*controller : nullptr);
  if (kind != Kind::kReset && !tables_.kept()) {
    throw RpcError(kUnavailable, "no state directory: set daemon.state_dir to keep learned tables");
  }
  const auto name_of = [this](tables::LearnerRef learner) {
    return fmt::format("{} {}", tables_.gateway().joint_name(learner),
                       tables_.gateway().instance(learner).descriptor().name);
  };
  if (kind == Kind::kImport) {
    for (const tables::LearnerRef& learner : job->learners) {
      try {
        job->blobs.push_back(tables_.read(learner));
      } catch (const std::exception& e) {
        throw RpcError(kIoError,
                       fmt::format("{}: cannot load its table: {}", name_of(learner), e.what()));
      }
    }
  }
  return Reply::later([this, job, kind, name_of]() -> std::optional<Json> {
    for (;;) {
      if (!job->call) {
        if (job->next == job->learners.size()) return Json{{"tables", job->done}};
        const tables::LearnerRef learner = job->learners[job->next];
        job->call = tables_.gateway().start(kind, learner,
                                            kind == Kind::kImport
                                                ? std::span<const std::byte>(job->blobs[job->next])
                                                : std::span<const std::byte>());
        job->deadline = std::chrono::steady_clock::now() + kRtTimeout;
      }
      const tables::LearnerRef learner = job->call->learner();
      if (!job->call->poll()) {
        if (std::chrono::steady_clock::now() < job->deadline) return std::nullopt;
        throw RpcError(kTimeout,
                       fmt::format("{}: the RT thread did not serve the request within {} s",
                                   name_of(learner), kRtTimeout.count()),
                       Json{{"completed", job->done}});
      }
      if (!job->call->ok()) {
        throw RpcError(kRefused, job->call->error(), Json{{"completed", job->done}});
      }
      Json entry{{"joint", tables_.gateway().joint_name(learner)},
                 {"controller", tables_.gateway().instance(learner).descriptor().name},
                 {"tick", job->call->tick()}};
      if (kind != Kind::kReset) entry["file"] = tables_.file_of(learner).string();
      if (kind == Kind::kExport) {
        try {
          tables_.write(learner, job->call->state());
        } catch (const std::exception& e) {
          throw RpcError(kIoError, fmt::format("{}: {}", name_of(learner), e.what()),
                         Json{{"completed", job->done}});
        }
        entry["bytes"] = job->call->state().size();
      }
      job->done.push_back(std::move(entry));
      job->call.reset();
      ++job->next;
    }
  });
}

Json DaemonService::stats() const {
  const core::LoopCounters loop = loop_.counters();
  const rt::ClockCounters clock = clock_.counters();
  const rt::LatencySummary latency = clock_.latency().snapshot().summary();
  const core::SupervisorCounters supervisor = loop_.supervisor().counters();
  Json joints = Json::array();
  const auto& stacks = loop_.joints();
  for (std::size_t j = 0; j < stacks.size(); ++j) {
    Json joint{{"name", stacks[j].info.name},
               {"last_cycle_rms_deg", settings::degrees(loop_.last_cycle_rms(j))}};
    if (std::any_of(stacks[j].trajectory_stages.begin(), stacks[j].trajectory_stages.end(),
                    [](const auto& stage) { return stage->learner() != nullptr; })) {
      joint["learning"] = learning_mode(j);
      joint["frozen_by_supervisor"] = loop_.supervisor().frozen(j);
    }
    joints.push_back(std::move(joint));
  }
  Json boards = Json::array();
  for (std::size_t b = 0; b < loop_.board_count(); ++b) {
    const hal::BoardHealth health = loop_.board_health(b);
    boards.push_back(Json{{"board", b},
                          {"online", health.online},
                          {"armed", health.armed},
                          {"fault_bits", health.fault_bits},
                          {"stale_ticks", health.stale_ticks},
                          {"frames_lost", health.frames_lost}});
  }
  Json stats{{"time_s", loop_.time()},
             {"running", !loop_.finished()},
             {"motion_running", loop_.motion_running()},
             {"latency_us", control::latency_json(latency)},
             {"supervisor", control::fields_json(supervisor)},
             {"joints", std::move(joints)},
             {"boards", std::move(boards)}};
  control::add_fields(stats, loop);
  control::add_fields(stats, clock);
  if (server_stats_) stats["control"] = server_stats_();
  return stats;
}

Json DaemonService::cycle_notification(const core::CycleRecord& record) const {
  Json rms = Json::object();
  Json largest = Json::object();
  const auto& stacks = loop_.joints();
  for (std::size_t j = 0; j < record.joint_count && j < stacks.size(); ++j) {
    rms[stacks[j].info.name] = settings::degrees(record.rms[j]);
    largest[stacks[j].info.name] = settings::degrees(record.max_abs[j]);
  }
  return notification_message("cycle", Json{{"cycle", record.cycle},
                                            {"end_time_s", record.end_time},
                                            {"rms_deg", std::move(rms)},
                                            {"max_deg", std::move(largest)}});
}

void DaemonService::add_methods(Dispatcher& dispatcher) {
  const auto none = [](const Params& params) { params.allow_only({}); };
  dispatcher.add(
      {"methods", "", "every method with its parameters and a summary"},
      [&dispatcher, none](const Params& params, Session&) -> Reply {
        none(params);
        Json list = Json::array();
        for (const MethodInfo& m : dispatcher.methods()) {
          list.push_back(Json{{"method", m.name}, {"params", m.params}, {"summary", m.summary}});
        }
        return Json{{"methods", std::move(list)}};
      });
  dispatcher.add({"joints.list", "", "the joints, their hardware, controller stacks and groups"},
                 [this, none](const Params& params, Session&) -> Reply {
                   none(params);
                   return joints_list();
                 });
  dispatcher.add({"params.list", "joints",
                  "every declared parameter of the selected joints' controllers, with its value, "
                  "range, unit and configured value"},
                 [this](const Params& params, Session&) -> Reply { return params_list(params); });
  dispatcher.add({"params.get", "joints, param", "one parameter's value on the selected joints"},
                 [this](const Params& params, Session&) -> Reply { return params_get(params); });
  dispatcher.add({"params.set", "joints, param, value",
                  "set a runtime parameter on the selected joints; answered with the tick from "
                  "which it took effect"},
                 [this](const Params& params, Session&) { return params_set(params); });
  dispatcher.add({"learning.set", "joints, mode",
                  "learning per joint: on, frozen (the table is applied, not changed) or off (no "
                  "correction, no learning)"},
                 [this](const Params& params, Session&) -> Reply { return learning_set(params); });
  dispatcher.add(
      {"tables.save", "[joints], [controller]", "save the learned tables into the state directory"},
      [this](const Params& params, Session&) {
        return table_job(tables::LearnerCall::Kind::kExport, params);
      });
  dispatcher.add(
      {"tables.load", "[joints], [controller]", "load the learned tables from the state directory"},
      [this](const Params& params, Session&) {
        return table_job(tables::LearnerCall::Kind::kImport, params);
      });
  dispatcher.add({"tables.reset", "[joints], [controller]", "forget what the learners learned"},
                 [this](const Params& params, Session&) {
                   return table_job(tables::LearnerCall::Kind::kReset, params);
                 });
  dispatcher.add({"stats", "",
                  "loop ticks, overruns, wake-up latency, per-joint RMS of the last cycle, "
                  "learning, board health"},
                 [this, none](const Params& params, Session&) -> Reply {
                   none(params);
                   return stats();
                 });
  const auto stream = [](const Params& params) {
    params.allow_only({"stream"});
    std::string name = params.string("stream");
    if (name != "cycles") {
      throw RpcError(kInvalidParams, fmt::format("no stream \"{}\" (there is: cycles)", name));
    }
    return name;
  };
  dispatcher.add({"subscribe", "stream",
                  "receive a \"cycle\" notification with every joint's RMS after each motion "
                  "cycle"},
                 [stream](const Params& params, Session& session) -> Reply {
                   const std::string name = stream(params);
                   session.subscribe(name, true);
                   return Json{{"subscribed", name}};
                 });
  dispatcher.add({"unsubscribe", "stream", "stop the notifications of a stream"},
                 [stream](const Params& params, Session& session) -> Reply {
                   const std::string name = stream(params);
                   session.subscribe(name, false);
                   return Json{{"unsubscribed", name}};
                 });
  const auto motion = [this, none](bool run) {
    return [this, none, run](const Params& params, Session&) -> Reply {
      none(params);
      refuse_if_stopped(loop_);
      loop_.request_motion(run);
      return Json{{"requested", run ? "start" : "stop"},
                  {"motion_running", loop_.motion_running()}};
    };
  };
  dispatcher.add({"motion.start", "", "start the cyclic motion again from its rest posture"},
                 motion(true));
  dispatcher.add({"motion.stop", "", "finish the current cycle and hold the rest posture"},
                 motion(false));
  dispatcher.add({"daemon.stop", "",
                  "controlled stop: commands ramp to zero, learned tables are saved, jointd exits"},
                 [this, none](const Params& params, Session&) -> Reply {
                   none(params);
                   loop_.request_stop();
                   return Json{{"stopping", true}};
                 });
}

}  // namespace jointd::service
