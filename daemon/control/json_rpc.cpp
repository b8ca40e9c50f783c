#include "control/json_rpc.hpp"

#include <fmt/format.h>

#include <algorithm>

namespace jointd::control {

namespace {

// The deepest nesting of arrays and objects in `text`, stopping early past `limit`. Run before
// parsing, so a line like [[[[...]]]] is refused before a recursive destructor or dump() meets it.
std::size_t nesting_depth(std::string_view text, std::size_t limit) {
  std::size_t depth = 0;
  std::size_t deepest = 0;
  bool in_string = false;
  bool escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) {
        escaped = false;
      } else if (c == '\\') {
        escaped = true;
      } else if (c == '"') {
        in_string = false;
      }
      continue;
    }
    if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      deepest = std::max(deepest, ++depth);
      if (deepest > limit) return deepest;
    } else if ((c == ']' || c == '}') && depth > 0) {
      --depth;
    }
  }
  return deepest;
}

const char* type_of(const Json& value) {
  return value.type_name();
}

Envelope invalid(Json id, const std::string& why) {
  Envelope e;
  e.id = std::move(id);
  e.error.emplace(kInvalidRequest, "invalid request: " + why);
  return e;
}

Envelope envelope_of(const Json& message) {
  if (!message.is_object()) {
    return invalid(nullptr, fmt::format("expected an object, found {}", type_of(message)));
  }
  // The id is echoed in the answer only when it is one JSON-RPC allows.
  Json id;
  bool has_id = false;
  if (const auto found = message.find("id"); found != message.end()) {
    if (!found->is_string() && !found->is_number() && !found->is_null()) {
      return invalid(nullptr,
                     fmt::format("id must be a string, a number or null, not {}", type_of(*found)));
    }
    id = *found;
    has_id = true;
  }
  const auto version = message.find("jsonrpc");
  if (version == message.end() || !version->is_string() || *version != "2.0") {
    return invalid(id, "\"jsonrpc\" must be \"2.0\"");
  }
  const auto method = message.find("method");
  if (method == message.end() || !method->is_string()) {
    return invalid(id, "\"method\" must be a string");
  }
  // From here on a message without an id is a notification: whatever is wrong with its params,
  // it gets no answer (JSON-RPC 2.0, section 4.1).
  Envelope e;
  e.id = id;
  e.notification = !has_id;
  e.method = method->get<std::string>();
  if (const auto params = message.find("params"); params != message.end()) {
    if (params->is_array()) {
      e.error.emplace(kInvalidParams, "params must be an object of named parameters");
    } else if (!params->is_object()) {
      e.error.emplace(
          kInvalidRequest,
          fmt::format("invalid request: params must be an object, not {}", type_of(*params)));
    } else {
      e.params = *params;
    }
  }
  return e;
}

}  // namespace

ParsedLine parse_line(std::string_view line, const ParseLimits& limits) {
  ParsedLine parsed;
  if (nesting_depth(line, limits.max_depth) > limits.max_depth) {
    parsed.requests.push_back(
        invalid(nullptr, fmt::format("nested deeper than {} levels", limits.max_depth)));
    return parsed;
  }
  Json message;
  try {
    message = Json::parse(line);
  } catch (const Json::exception& e) {  // also a number beyond a double's range (1e400)
    Envelope error;
    error.error.emplace(kParseError, fmt::format("parse error: {}", e.what()));
    parsed.requests.push_back(std::move(error));
    return parsed;
  }
  if (!message.is_array()) {
    parsed.requests.push_back(envelope_of(message));
    return parsed;
  }
  if (message.empty()) {
    parsed.requests.push_back(invalid(nullptr, "an empty batch"));
    return parsed;
  }
  if (message.size() > limits.max_batch) {
    parsed.requests.push_back(invalid(nullptr, fmt::format("a batch of {} requests; at most {}",
                                                           message.size(), limits.max_batch)));
    return parsed;
  }
  parsed.batch = true;
  for (const Json& element : message) parsed.requests.push_back(envelope_of(element));
  return parsed;
}

Json result_message(const Json& id, Json result) {
  return Json{{"jsonrpc", "2.0"}, {"id", id}, {"result", std::move(result)}};
}

Json error_message(const Json& id, const RpcError& error) {
  Json body{{"code", error.code()}, {"message", error.what()}};
  if (!error.data().is_null()) body["data"] = error.data();
  return Json{{"jsonrpc", "2.0"}, {"id", id}, {"error", std::move(body)}};
}

Json notification_message(std::string_view method, Json params) {
  return Json{{"jsonrpc", "2.0"}, {"method", method}, {"params", std::move(params)}};
}

std::string serialize(const Json& message) {
  return message.dump(-1, ' ', false, Json::error_handler_t::replace);
}

Params::Params(const Json& params) : params_(&params) {
  if (!params.is_null() && !params.is_object()) {
    throw RpcError(kInvalidParams, "params must be an object of named parameters");
  }
}

void Params::allow_only(std::initializer_list<std::string_view> names) const {
  if (params_->is_null()) return;
  for (const auto& [key, value] : params_->items()) {
    if (std::find(names.begin(), names.end(), key) != names.end()) continue;
    std::string known;
    for (std::string_view name : names)
      known += fmt::format("{}{}", known.empty() ? "" : ", ", name);
    throw RpcError(kInvalidParams, fmt::format("unknown parameter \"{}\" (this method takes {})",
                                               key, known.empty() ? std::string("none") : known));
  }
}

const Json* Params::find(std::string_view name) const {
  if (params_->is_null()) return nullptr;
  const auto found = params_->find(name);
  return found == params_->end() ? nullptr : &*found;
}

const Json& Params::required(std::string_view name) const {
  const Json* value = find(name);
  if (value == nullptr)
    throw RpcError(kInvalidParams, fmt::format("missing parameter \"{}\"", name));
  return *value;
}

std::string Params::string(std::string_view name) const {
  const Json& value = required(name);
  if (!value.is_string()) {
    throw RpcError(kInvalidParams,
                   fmt::format("\"{}\" must be a string, not {}", name, type_of(value)));
  }
  return value.get<std::string>();
}

std::optional<std::string> Params::optional_string(std::string_view name) const {
  if (find(name) == nullptr) return std::nullopt;
  return string(name);
}

}  // namespace jointd::control
