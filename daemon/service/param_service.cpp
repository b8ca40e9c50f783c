#include "service/param_service.hpp"

#include <fmt/format.h>
#include <jointd/settings/spelling.hpp>

#include <chrono>
#include <memory>
#include <optional>

#include "loader/params.hpp"
#include "service/service_support.hpp"

namespace jointd::service {

// The methods speak the control protocol's vocabulary (Json, RpcError, its error codes).
using namespace control;  // NOLINT(google-build-using-namespace)

namespace {

// The socket's value for the policy: a string as text, a bool (of a bool parameter) as 0 or 1, a
// number as it is.
loader::ParamVerdict admit(const loader::ParamPolicy& policy, const Json& value,
                           double configured) {
  constexpr loader::ParamChange kRunning = loader::ParamChange::kWhileActive;
  if (value.is_string()) return policy.admit(value.get<std::string>(), kRunning, configured);
  return policy.admit(value.is_boolean() ? (value.get<bool>() ? 1.0 : 0.0) : value.get<double>(),
                      kRunning, configured);
}

int error_code_for(loader::ParamRule broken) {
  const bool not_permitted =
      broken == loader::ParamRule::kRuntime || broken == loader::ParamRule::kLimit;
  return not_permitted ? kNotPermitted : kInvalidParams;
}

}  // namespace

ParamService::ParamService(core::ControlLoop& loop, const JointSelector& selector)
    : loop_(loop), selector_(selector) {
  // What the config gave each controller: the bounds a runtime change may tighten, not loosen.
  for (const core::JointStack& stack : loop_.joints()) {
    for (const core::ControllerInstance* stage : stages_of(stack)) {
      configured_[stage].assign(stage->params().begin(), stage->params().end());
    }
  }
}

std::vector<ParamService::ParamRef> ParamService::find(const Selection& selection,
                                                       std::string_view name) const {
  const std::size_t dot = name.find('.');
  const std::string_view controller = dot == std::string_view::npos ? "" : name.substr(0, dot);
  const std::string_view param = dot == std::string_view::npos ? name : name.substr(dot + 1);
  std::vector<ParamRef> found;
  std::vector<std::string> declared;  // by the selected joints' stages: PARAM and CONTROLLER.PARAM
  for (std::size_t j : selection.joints) {
    std::vector<ParamRef> in_joint;
    std::vector<std::string> stack;
    for (core::ControllerInstance* stage : stages_of(loop_.joints()[j])) {
      const jointd_controller_descriptor& d = stage->descriptor();
      stack.push_back(d.name);
      for (std::size_t p = 0; p < d.param_count; ++p) {
        declared.push_back(controller.empty() ? d.params[p].name
                                              : fmt::format("{}.{}", d.name, d.params[p].name));
      }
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
                     fmt::format("joint {} has no parameter \"{}\"{} (its stack: {})", joint, name,
                                 settings::did_you_mean(name, declared),
                                 stack.empty() ? "empty" : joined(stack)));
    }
    found.insert(found.end(), in_joint.begin(), in_joint.end());
  }
  if (found.empty()) {
    throw RpcError(kInvalidParams,
                   fmt::format("none of the joints selected by \"{}\" has a parameter \"{}\"{}",
                               selection.text, name, settings::did_you_mean(name, declared)));
  }
  return found;
}

Json ParamService::describe(const ParamRef& ref, bool with_declaration) const {
  const jointd_controller_descriptor& d = ref.stage->descriptor();
  const jointd_param_decl& p = d.params[ref.index];
  const double value = ref.stage->params()[ref.index];
  Json entry{{"joint", loop_.joints()[ref.joint].info.name},
             {"controller", d.name},
             {"param", p.name},
             {"value", value},
             {"text", loader::format_param_value(p, value)},
             {"type", loader::param_type_name(p.type)},
             {"configured", configured_.at(ref.stage)[ref.index]}};
  if (!with_declaration) return entry;
  entry["unit"] = p.unit;
  entry["min"] = p.min_value;
  entry["max"] = p.max_value;
  entry["default"] = p.default_value;
  entry["runtime"] = (p.flags & JOINTD_PARAM_RUNTIME) != 0u;
  entry["limit"] = (p.flags & JOINTD_PARAM_LIMIT) != 0u;
  entry["auto"] = (p.flags & JOINTD_PARAM_AUTO) != 0u;
  entry["doc"] = p.doc;
  if (p.type == JOINTD_PARAM_ENUM) {
    Json choices = Json::array();
    for (const char* const* c = p.choices; *c != nullptr; ++c) choices.push_back(*c);
    entry["choices"] = std::move(choices);
  }
  return entry;
}

Json ParamService::list(const Params& params) const {
  params.allow_only({"joints"});
  const Selection selection = selector_.select(params.find("joints"));
  Json list = Json::array();
  for (std::size_t j : selection.joints) {
    for (core::ControllerInstance* stage : stages_of(loop_.joints()[j])) {
      for (std::size_t i = 0; i < stage->descriptor().param_count; ++i) {
        list.push_back(describe({j, stage, i}, true));
      }
    }
  }
  return Json{{"params", std::move(list)}};
}

Json ParamService::get(const Params& params) const {
  params.allow_only({"joints", "param"});
  const std::string name = params.string("param");
  Json list = Json::array();
  for (const ParamRef& ref : find(selector_.select(params.find("joints")), name)) {
    list.push_back(describe(ref, false));
  }
  return Json{{"params", std::move(list)}};
}

Reply ParamService::set(const Params& params) {
  params.allow_only({"joints", "param", "value"});
  const std::string name = params.string("param");
  const Json& value = params.required("value");
  if (!value.is_number() && !value.is_boolean() && !value.is_string()) {
    throw RpcError(kInvalidParams, fmt::format("\"value\" must be a number, a bool or a string, "
                                               "not {}",
                                               value.type_name()));
  }
  const std::vector<ParamRef> refs = find(selector_.select(params.find("joints")), name);
  refuse_if_stopped(loop_);
  // Everything is checked before anything is published: a change applies to all or to none.
  std::vector<Change> changes;
  changes.reserve(refs.size());
  for (const ParamRef& ref : refs) changes.push_back(checked_change(ref, value));
  return publish(std::move(changes));
}

ParamService::Change ParamService::checked_change(const ParamRef& ref, const Json& value) const {
  const jointd_param_decl& decl = ref.stage->descriptor().params[ref.index];
  if (value.is_boolean() && decl.type != JOINTD_PARAM_BOOL) {
    // JSON true is no number: taking it as 1 would let a mistyped request set a gain.
    throw RpcError(
        kInvalidParams,
        fmt::format("joint {}: {}.{}: {} is a bool; this parameter is {} (give a number)",
                    loop_.joints()[ref.joint].info.name, ref.stage->descriptor().name, decl.name,
                    value.dump(), loader::param_type_name(decl.type)));
  }
  const loader::ParamPolicy policy(ref.stage->descriptor(), ref.index);
  loader::ParamVerdict verdict = admit(policy, value, configured_.at(ref.stage)[ref.index]);
  if (!verdict.admitted()) {
    throw RpcError(
        error_code_for(verdict.broken),
        fmt::format("joint {}: {}", loop_.joints()[ref.joint].info.name, verdict.problem));
  }
  Change change{ref,
                {ref.stage->params().begin(), ref.stage->params().end()},
                ref.stage->params()[ref.index]};
  change.values[ref.index] = verdict.value;
  return change;
}

std::string ParamService::audit(const Json&, const Json& result) {
  std::string text;
  for (const Json& change : result.at("changes")) {
    // As a person writes them: an enum's choice by name, not its index.
    text += fmt::format(
        "{}{} {}.{} {} -> {} from tick {}", text.empty() ? "" : "; ",
        change.at("joint").get<std::string>(), change.at("controller").get<std::string>(),
        change.at("param").get<std::string>(), change.at("previous_text").get<std::string>(),
        change.at("text").get<std::string>(), change.at("tick").get<std::uint64_t>());
  }
  return text;
}

Reply ParamService::publish(std::vector<Change> changes) {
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
    entry["previous_text"] = loader::format_param_value(
        change.ref.stage->descriptor().params[change.ref.index], change.previous);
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
      if (on_change_) on_change_(list);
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

}  // namespace jointd::service
