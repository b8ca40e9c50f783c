// JSON-RPC 2.0 over lines of text (one message per line), as the control socket speaks it: the
// envelope of a request line (a request, a notification or a batch) parsed and checked, the
// response messages built, and typed access to a request's named parameters. Pure: no I/O, no
// threads; every malformed input becomes an RpcError, never a crash (fuzzed: fuzz/control_request).
#pragma once

#include <nlohmann/json.hpp>

#include <cstddef>
#include <initializer_list>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace jointd::control {

using Json = nlohmann::json;

enum ErrorCode : int {
  // JSON-RPC 2.0's own.
  kParseError = -32700,      // the line is not JSON (or holds a number beyond a double's range)
  kInvalidRequest = -32600,  // JSON, but not a request (also: too long, too deep, batch too big)
  kMethodNotFound = -32601,
  kInvalidParams = -32602,  // a missing or mistyped field, an unknown joint or parameter, a value
                            // outside its declared range
  kInternalError = -32603,
  // jointd's (the range JSON-RPC leaves to servers).
  kNotPermitted = -32001,  // the peer is not allowed, or may only read; a limit would be
                           // loosened; not a runtime parameter
  kTimeout = -32002,       // the RT thread did not acknowledge in time
  kUnavailable = -32003,   // the control loop has stopped; no state directory; too many clients
  kRefused = -32004,       // refused: a controller (a table of another shape), the drives
  kIoError = -32005,       // a table file could not be read or written
};

class RpcError : public std::runtime_error {
 public:
  RpcError(int code, const std::string& message, Json data = nullptr)
      : std::runtime_error(message), code_(code), data_(std::move(data)) {}
  int code() const noexcept { return code_; }
  const Json& data() const noexcept { return data_; }

 private:
  int code_;
  Json data_;
};

struct ParseLimits {
  std::size_t max_depth = 32;  // nesting of arrays and objects
  std::size_t max_batch = 64;  // requests in one batch
};

// One request of a line, ready to dispatch, or the error it already earned.
struct Envelope {
  Json id;                    // null when absent (a notification) or unusable
  bool notification = false;  // a request without an id: never answered, errors included
  std::string method;
  Json params;                    // an object or null
  std::optional<RpcError> error;  // set: answer with it, do not dispatch
};

struct ParsedLine {
  bool batch = false;              // the answers go out as one array
  std::vector<Envelope> requests;  // exactly one unless batch
};

ParsedLine parse_line(std::string_view line, const ParseLimits& limits);

Json result_message(const Json& id, Json result);
Json error_message(const Json& id, const RpcError& error);
Json notification_message(std::string_view method, Json params);
// One line without its '\n'; bytes that are not UTF-8 (echoed from a request) become U+FFFD.
std::string serialize(const Json& message);

// A request's named parameters with typed access; each mistake is an RpcError kInvalidParams
// naming the field and what it should be.
class Params {
 public:
  explicit Params(const Json& params);

  void allow_only(std::initializer_list<std::string_view> names) const;
  const Json* find(std::string_view name) const;  // nullptr when absent
  const Json& required(std::string_view name) const;
  std::string string(std::string_view name) const;
  std::optional<std::string> optional_string(std::string_view name) const;

 private:
  const Json* params_;  // an object, or null for none
};

}  // namespace jointd::control
