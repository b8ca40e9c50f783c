#include "app/foxglove_parameters.hpp"

#include <fmt/format.h>

#include <cmath>
#include <cstdint>
#include <memory>
#include <optional>
#include <string_view>
#include <utility>

namespace jointd::app {

using control::Json;

namespace {

// The connection a Foxglove request comes on, as the dispatcher sees it: the client's address in
// the audit log, the access the config gives.
class FoxgloveSession final : public control::Session {
 public:
  FoxgloveSession(control::Access access, const std::string& client)
      : peer_{0, static_cast<uid_t>(-1), access, client} {}
  const control::Peer& peer() const override { return peer_; }
  void subscribe(std::string_view, bool) override {}  // only params.* are called: no streams

 private:
  control::Peer peer_;
};

// One request line through the dispatcher. Dropped before its answer (the client left), it is
// abandoned: the log says a set may have taken effect.
class Request {
 public:
  Request(control::Dispatcher& dispatcher, control::Access access, const std::string& client,
          const Json& message)
      : session_(access, client),
        exchange_(dispatcher.handle(control::serialize(message), session_)) {}
  ~Request() {
    if (!answered_) exchange_.abandon();
  }
  Request(const Request&) = delete;
  Request& operator=(const Request&) = delete;

  // nullopt while a call waits for the RT thread; then the response (an array for a batch).
  std::optional<Json> poll() {
    if (!exchange_.poll()) return std::nullopt;
    answered_ = true;
    return Json::parse(exchange_.response());
  }

 private:
  FoxgloveSession session_;
  control::Exchange exchange_;
  bool answered_ = false;
};

Json rpc(std::size_t id, std::string_view method, Json params) {
  Json message{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}};
  if (!params.is_null()) message["params"] = std::move(params);
  return message;
}

// "knee.fam.alpha" as params.get's joints ("knee") and param ("fam.alpha").
std::optional<std::pair<std::string, std::string>> split_name(const std::string& name) {
  const std::size_t dot = name.find('.');
  if (dot == std::string::npos || dot == 0 || dot + 1 == name.size()) return std::nullopt;
  return std::pair{name.substr(0, dot), name.substr(dot + 1)};
}

constexpr const char* kNameForm =
    "not a parameter name: <joint>.<controller>.<param>, e.g. "
    "knee.fam.alpha";

}  // namespace

// A params.get batch, one call per name; answered with the values and each refusal's name.
struct FoxgloveParameters::Named {
  std::vector<std::string> names;    // by call id
  std::unique_ptr<Request> request;  // null: nothing to ask
  Json parameters = Json::array();
  std::vector<std::pair<std::string, std::string>> problems;  // name, why

  bool poll() {
    if (!request) return true;
    const std::optional<Json> answers = request->poll();
    if (!answers) return false;
    for (const Json& answer : *answers) {
      const std::string& name = names.at(answer.at("id").get<std::size_t>());
      if (answer.contains("error")) {
        problems.emplace_back(name, answer["error"]["message"].get<std::string>());
      } else {
        for (Json& p : foxglove_parameters(answer["result"]["params"])) {
          parameters.push_back(std::move(p));
        }
      }
    }
    request.reset();
    return true;
  }
};

FoxgloveParameters::FoxgloveParameters(control::Dispatcher& dispatcher, control::Access access)
    : dispatcher_(dispatcher), access_(access) {}

Json FoxgloveParameters::foxglove_parameters(const Json& entries) {
  Json list = Json::array();
  for (const Json& entry : entries) {
    const std::string type = entry.at("type").get<std::string>();
    const double value = entry.at("value").get<double>();
    Json parameter{{"name", fmt::format("{}.{}.{}", entry.at("joint").get<std::string>(),
                                        entry.at("controller").get<std::string>(),
                                        entry.at("param").get<std::string>())}};
    if (type == "bool") {
      parameter["value"] = value != 0;
    } else if (type == "enum") {
      parameter["value"] = entry.at("text");
    } else if (type == "int") {
      parameter["value"] = static_cast<std::int64_t>(std::llround(value));
    } else {
      parameter["value"] = value;
      parameter["type"] = "float64";  // 1.0 stays a double in Foxglove's panel
    }
    list.push_back(std::move(parameter));
  }
  return list;
}

std::shared_ptr<FoxgloveParameters::Named> FoxgloveParameters::get_named(
    const std::vector<std::string>& names, const std::string& client) {
  auto named = std::make_shared<Named>();
  Json batch = Json::array();
  for (const std::string& name : names) {
    const auto split = split_name(name);
    if (!split) {
      named->problems.emplace_back(name, kNameForm);
      continue;
    }
    batch.push_back(rpc(named->names.size(), "params.get",
                        Json{{"joints", split->first}, {"param", split->second}}));
    named->names.push_back(name);
  }
  if (!batch.empty())
    named->request = std::make_unique<Request>(dispatcher_, access_, client, batch);
  return named;
}

live::ParameterPoll FoxgloveParameters::get(const std::vector<std::string>& names,
                                            const std::string& client) {
  if (names.empty()) {
    auto all = std::make_shared<Request>(dispatcher_, access_, client,
                                         rpc(0, "params.list", Json{{"joints", "all"}}));
    return [all]() -> std::optional<live::ParameterAnswer> {
      const std::optional<Json> answer = all->poll();
      if (!answer) return std::nullopt;
      live::ParameterAnswer out;
      if (answer->contains("error")) {
        out.problems.push_back((*answer)["error"]["message"].get<std::string>());
      } else {
        out.parameters = foxglove_parameters(answer->at("result").at("params"));
      }
      return out;
    };
  }
  std::shared_ptr<Named> named = get_named(names, client);
  return [named]() -> std::optional<live::ParameterAnswer> {
    if (!named->poll()) return std::nullopt;
    live::ParameterAnswer out{std::move(named->parameters), {}};
    for (const auto& [name, why] : named->problems) {
      out.problems.push_back(fmt::format("{}: {}", name, why));
    }
    return out;
  };
}

// A set batch, then a params.get of every parameter it named: the reply carries the values in
// effect, a refused one unchanged.
struct FoxgloveParameters::Setting {
  std::vector<std::string> names;  // by call id
  std::vector<std::string> reread;
  std::unique_ptr<Request> request;  // null: nothing to set, or answered
  std::shared_ptr<Named> reading;
  std::vector<std::pair<std::string, std::string>> problems;  // name, why

  // The params.set batch of Foxglove's `parameters`; a parameter that cannot be set is a
  // problem.
  Json batch_of(const Json& parameters) {
    Json batch = Json::array();
    for (const Json& parameter : parameters) {
      if (!parameter.is_object() || !parameter.contains("name") || !parameter["name"].is_string()) {
        problems.emplace_back("setParameters", "a parameter without a name");
        continue;
      }
      const std::string name = parameter["name"].get<std::string>();
      const auto split = split_name(name);
      if (!split) {
        problems.emplace_back(name, kNameForm);
        continue;
      }
      reread.push_back(name);
      const Json value = parameter.value("value", Json());
      if (!value.is_number() && !value.is_boolean() && !value.is_string()) {
        problems.emplace_back(name, value.is_null()
                                        ? std::string("jointd's parameters cannot be unset")
                                        : fmt::format("{} is not a single value", value.dump()));
        continue;
      }
      batch.push_back(
          rpc(names.size(), "params.set",
              Json{{"joints", split->first}, {"param", split->second}, {"value", value}}));
      names.push_back(name);
    }
    return batch;
  }

  // Whether the set batch has its answers; each refusal a problem.
  bool set_answered() {
    if (!request) return true;
    const std::optional<Json> answers = request->poll();
    if (!answers) return false;
    for (const Json& answer : *answers) {
      if (!answer.contains("error")) continue;
      problems.emplace_back(names.at(answer.at("id").get<std::size_t>()),
                            answer["error"]["message"].get<std::string>());
    }
    request.reset();
    return true;
  }

  // Once `reading` answered: the values, the set's problems and the read's others.
  live::ParameterAnswer answer() {
    live::ParameterAnswer out{std::move(reading->parameters), {}};
    for (const auto& [name, why] : problems) {
      out.problems.push_back(fmt::format("{} not set: {}", name, why));
    }
    // A name the set refused already says why; its read would say it again.
    for (const auto& [name, why] : reading->problems) {
      bool told = false;
      for (const auto& problem : problems) told = told || problem.first == name;
      if (!told) out.problems.push_back(fmt::format("{}: {}", name, why));
    }
    return out;
  }
};

live::ParameterPoll FoxgloveParameters::set(const Json& parameters, const std::string& client) {
  auto setting = std::make_shared<Setting>();
  const Json batch = setting->batch_of(parameters);
  if (!batch.empty()) {
    setting->request = std::make_unique<Request>(dispatcher_, access_, client, batch);
  }
  return [this, setting, client]() -> std::optional<live::ParameterAnswer> {
    if (!setting->reading) {
      if (!setting->set_answered()) return std::nullopt;
      setting->reading = get_named(setting->reread, client);
    }
    if (!setting->reading->poll()) return std::nullopt;
    return setting->answer();
  };
}

}  // namespace jointd::app
