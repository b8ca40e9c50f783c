#include "service/daemon_service.hpp"

#include <fmt/format.h>

#include <string>
#include <vector>

#include "service/service_support.hpp"

namespace jointd::service {

// The methods speak the control protocol's vocabulary (Json, RpcError, its error codes).
using namespace control;  // NOLINT(google-build-using-namespace)

namespace {

std::vector<std::string> joint_names(const core::ControlLoop& loop) {
  std::vector<std::string> names;
  names.reserve(loop.joints().size());
  for (const core::JointStack& stack : loop.joints()) names.push_back(stack.info.name);
  return names;
}

constexpr Access kReadOnly = Access::kReadOnly;

// The audit of a table job: "reset knee fam (tick 768), hip fam (tick 768)".
Audit table_audit(const char* verb) {
  return [verb](const Json&, const Json& result) {
    std::string tables;
    for (const Json& t : result.at("tables")) {
      tables += fmt::format("{}{} {} (tick {})", tables.empty() ? "" : ", ",
                            t.at("joint").get<std::string>(), t.at("controller").get<std::string>(),
                            t.at("tick").get<std::uint64_t>());
    }
    return fmt::format("{} {} of motion {}", verb, tables, result.at("motion").get<std::string>());
  };
}

// A method that takes no params.
template <typename Body>
Handler without_params(Body body) {
  return [body](const Params& params, Session&) -> Reply {
    params.allow_only({});
    return body();
  };
}

}  // namespace

DaemonService::DaemonService(core::ControlLoop& loop, const rt::LoopClock& clock,
                             tables::LearnedTables& tables, JointGroups groups)
    : loop_(loop),
      selector_(joint_names(loop), std::move(groups)),
      params_(loop, selector_),
      tables_(loop, tables, selector_),
      status_(loop, clock, selector_),
      drives_(loop),
      stream_(loop) {
  status_.add_stats_section("setpoints", [this] { return stream_.stats(); });
}

void DaemonService::add_methods(Dispatcher& dispatcher) {
  using Kind = tables::LearnerCall::Kind;
  dispatcher.add(
      {"methods", "", "every method with its parameters, a summary and who may call it", kReadOnly},
      without_params([&dispatcher] {
        Json list = Json::array();
        for (const MethodInfo* m : dispatcher.methods()) {
          list.push_back(Json{{"method", m->name},
                              {"params", m->params},
                              {"summary", m->summary},
                              {"access", access_name(m->access)}});
        }
        return Json{{"methods", std::move(list)}};
      }));
  dispatcher.add(
      {"joints.list", "", "the joints, their hardware, controller stacks and groups", kReadOnly},
      without_params([this] { return status_.joints_list(); }));
  dispatcher.add({"params.list", "joints",
                  "every declared parameter of the selected joints' controllers, with its value, "
                  "range, unit and configured value",
                  kReadOnly},
                 [this](const Params& params, Session&) -> Reply { return params_.list(params); });
  dispatcher.add(
      {"params.get", "joints, param", "one parameter's value on the selected joints", kReadOnly},
      [this](const Params& params, Session&) -> Reply { return params_.get(params); });
  dispatcher.add({"params.set", "joints, param, value",
                  "set a runtime parameter on the selected joints; answered with the tick from "
                  "which it took effect",
                  Access::kOperator, &ParamService::audit},
                 [this](const Params& params, Session&) { return params_.set(params); });
  dispatcher.add(
      {"learning.set", "joints, mode",
       "learning per joint: on, frozen (the table is applied, not changed) or off (no "
       "correction, no learning)",
       Access::kOperator, &TableService::learning_audit},
      [this](const Params& params, Session&) -> Reply { return tables_.learning_set(params); });
  const auto table_job = [this](Kind kind) {
    return [this, kind](const Params& params, Session&) { return tables_.table_job(kind, params); };
  };
  dispatcher.add(
      {"tables.save", "[joints], [controller], [motion]",
       "save the learned tables into the state directory", Access::kOperator, table_audit("saved")},
      table_job(Kind::kExport));
  dispatcher.add({"tables.load", "[joints], [controller], [motion]",
                  "load the learned tables from the state directory", Access::kOperator,
                  table_audit("loaded")},
                 table_job(Kind::kImport));
  dispatcher.add({"tables.reset", "[joints], [controller], [motion]",
                  "forget what the learners learned", Access::kOperator, table_audit("reset")},
                 table_job(Kind::kReset));
  dispatcher.add({"stats", "",
                  "loop ticks, overruns, wake-up latency, per-joint RMS of the last cycle, "
                  "learning, board health",
                  kReadOnly},
                 without_params([this] { return status_.stats(); }));
  add_stream_methods(dispatcher);
  add_run_methods(dispatcher);
}

void DaemonService::add_stream_methods(Dispatcher& dispatcher) {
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
                  "cycle",
                  kReadOnly},
                 [stream](const Params& params, Session& session) -> Reply {
                   const std::string name = stream(params);
                   session.subscribe(name, true);
                   return Json{{"subscribed", name}};
                 });
  dispatcher.add({"unsubscribe", "stream", "stop the notifications of a stream", kReadOnly},
                 [stream](const Params& params, Session& session) -> Reply {
                   const std::string name = stream(params);
                   session.subscribe(name, false);
                   return Json{{"unsubscribed", name}};
                 });
}

void DaemonService::add_run_methods(Dispatcher& dispatcher) {
  drives_.add_methods(dispatcher);
  stream_.add_methods(dispatcher);
  dispatcher.add(
      {"daemon.stop", "",
       "controlled stop: commands ramp to zero, learned tables are saved, jointd exits",
       Access::kOperator,
       [](const Json&, const Json&) { return std::string("controlled stop requested"); }},
      without_params([this] {
        loop_.request_stop();
        return Json{{"stopping", true}};
      }));
}

}  // namespace jointd::service
