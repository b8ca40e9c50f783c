// The method table of the control socket and the life of one request line. A handler answers at
// once or, when the answer depends on the RT thread (a parameter's acknowledgement, a table export
// through the mailbox), returns work that the server polls until it finishes: the thread serving
// the socket never waits for the RT thread, and the RT thread never waits for anyone.
//
// Pure and single-threaded: the server's thread (or a test, or the fuzzer) calls handle() and
// Exchange::poll(); nothing here blocks.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "control/json_rpc.hpp"

namespace jointd::control {

// The connection a request came on: what a handler may change about it.
class Session {
 public:
  virtual ~Session() = default;
  // Start or stop sending the notifications of `stream` to this connection.
  virtual void subscribe(std::string_view stream, bool on) = 0;
};

// A handler's answer: a result now, or a poll function returning nullopt until the result is
// ready. Both a handler and a poll function may throw RpcError.
class Reply {
 public:
  using Poll = std::function<std::optional<Json>()>;

  Reply(Json result) : result_(std::move(result)) {}  // NOLINT: a result converts to a reply
  static Reply later(Poll poll) {
    Reply reply(nullptr);
    reply.result_.reset();
    reply.poll_ = std::move(poll);
    return reply;
  }

 private:
  friend class Dispatcher;
  std::optional<Json> result_;
  Poll poll_;
};

using Handler = std::function<Reply(const Params& params, Session& session)>;

struct MethodInfo {
  std::string name;     // "params.set"
  std::string params;   // "joints, param, value"
  std::string summary;  // one line
};

struct DispatchCounters {
  std::uint64_t requests = 0;  // requests and notifications dispatched or refused
  std::uint64_t errors = 0;    // of them, answered with an error
};

// The answers to one line: ready at once, or after some polls.
class Exchange {
 public:
  // Advances the calls still waiting; true once every one has its answer.
  bool poll();
  // The line to send back (without '\n'), valid once poll() returned true; empty when the line
  // held only notifications.
  std::string response() const;

 private:
  friend class Dispatcher;
  struct Call {
    Json id;
    bool notification = false;
    Reply::Poll pending;          // set while waiting
    std::optional<Json> message;  // the answer (result or error message)
  };
  bool batch_ = false;
  std::vector<Call> calls_;
  std::atomic<std::uint64_t>* errors_ = nullptr;
};

class Dispatcher {
 public:
  explicit Dispatcher(ParseLimits limits = {}) : limits_(limits) {}
  // Exchanges count their errors here: it stays where it was made.
  Dispatcher(const Dispatcher&) = delete;
  Dispatcher& operator=(const Dispatcher&) = delete;

  void add(MethodInfo info, Handler handler);
  std::span<const MethodInfo> methods() const noexcept { return infos_; }

  // Parses `line` and starts its calls. Never throws: every failure is an answer.
  Exchange handle(std::string_view line, Session& session);

  DispatchCounters counters() const noexcept {
    return {requests_.load(std::memory_order_relaxed), errors_.load(std::memory_order_relaxed)};
  }

 private:
  ParseLimits limits_;
  std::vector<MethodInfo> infos_;
  std::map<std::string, Handler, std::less<>> handlers_;
  std::atomic<std::uint64_t> requests_{0};
  std::atomic<std::uint64_t> errors_{0};
};

}  // namespace jointd::control
