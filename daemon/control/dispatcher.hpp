// The method table of the control socket and the life of one request line. A handler answers at
// once or, when the answer depends on the RT thread (a parameter's acknowledgement, a table export
// through the mailbox), returns work that the server polls until it finishes: the thread serving
// the socket never waits for the RT thread, and the RT thread never waits for anyone.
//
// Who may call what is part of each method's registration: a method is for operators unless it is
// registered read-only, so a method added later that changes something is refused to read-only
// peers without anyone remembering to. Every answered call of an operator method is logged (spdlog
// info) with the peer's uid and pid and what it changed (but for a method registered as counted,
// not audited call by call); a refused one is logged as a warning.
//
// Callers are serialized: handle(), Exchange::poll() and Exchange::abandon() take the dispatcher's
// one mutex, so the methods behind it (the single writer of every parameter triple buffer) run on
// one thread at a time though two threads call them: the control socket's and the live view's
// (Foxglove's parameters, app/foxglove_parameters.hpp). The RT thread never takes that mutex, and
// nothing under it waits for the RT thread (a call that does returns work to poll), so a caller
// waits at most for another's handler, never for a tick.
#pragma once

#include <sys/types.h>

#include <atomic>
#include <cstdint>
#include <functional>
#include <map>
#include <mutex>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "control/json_rpc.hpp"

namespace jointd::control {

// What a peer may do: read (stats, lists, the cycle stream) or also change things (parameters,
// learning, tables, motion, drives, stopping the daemon).
enum class Access { kReadOnly, kOperator };

// Who is on the other end of a connection, as the server found from its credentials.
struct Peer {
  pid_t pid = 0;
  uid_t uid = 0;
  Access access = Access::kReadOnly;
  // Who it is in the log when not a process on this machine (e.g. "foxglove client
  // 127.0.0.1:51234"); empty: "uid U pid P".
  std::string name;
};

// The peer as the log and the messages name it: "uid 1000 pid 4242" or its name.
std::string peer_name(const Peer& peer);

// The connection a request came on: who sent it, and what a handler may change about it.
class Session {
 public:
  virtual ~Session() = default;
  virtual const Peer& peer() const = 0;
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

// The audit log's account of an answered operator call, from its params and result: what changed,
// e.g. "knee fam.alpha 0.05 -> 0.1 from tick 755".
using Audit = std::function<std::string(const Json& params, const Json& result)>;

struct MethodInfo {
  std::string name;                   // "params.set"
  std::string params;                 // "joints, param, value"
  std::string summary;                // one line
  Access access = Access::kOperator;  // read-only methods say so
  Audit audit = {};                   // none: the params and the result as JSON
  // false: a high-rate operator method (setpoints.send, 50 a second) that is not logged call by
  // call; its service counts the calls and audits the start and end of what they belong to.
  bool audit_each_call = true;
};

const char* access_name(Access access) noexcept;  // "read-only", "operator"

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
  // The connection closed before every answer came: an operator call still waiting may have
  // changed something already (a parameter is published before its acknowledgement), so it is
  // logged as accepted, its outcome unknown.
  void abandon();

 private:
  friend class Dispatcher;
  struct Call {
    Json id;
    bool notification = false;
    const MethodInfo* method = nullptr;  // an operator method: audited when answered
    Peer peer;
    Json params;
    Reply::Poll pending;          // set while waiting
    std::optional<Json> message;  // the answer (result or error message)
  };
  static void audit(const Call& call);

  bool batch_ = false;
  std::vector<Call> calls_;
  std::atomic<std::uint64_t>* errors_ = nullptr;
  std::mutex* callers_ = nullptr;  // the dispatcher's
};

class Dispatcher {
 public:
  explicit Dispatcher(ParseLimits limits = {}) : limits_(limits) {}
  // Exchanges count their errors here: it stays where it was made.
  Dispatcher(const Dispatcher&) = delete;
  Dispatcher& operator=(const Dispatcher&) = delete;

  // Throws std::logic_error for a name registered before.
  void add(MethodInfo info, Handler handler);
  // In the order added.
  const std::vector<const MethodInfo*>& methods() const noexcept { return order_; }
  // Who the operators are, for the message refusing a read-only peer ("root, jointd's own user
  // and group robot (daemon.control.operator_group)").
  void set_operators(std::string who) { operators_ = std::move(who); }

  // Parses `line` and starts its calls. Never throws: every failure is an answer.
  Exchange handle(std::string_view line, Session& session);

  DispatchCounters counters() const noexcept {
    return {requests_.load(std::memory_order_relaxed), errors_.load(std::memory_order_relaxed)};
  }

 private:
  struct Method {
    MethodInfo info;
    Handler handler;
  };
  // One request of a line, refused or handed to its method.
  Exchange::Call start_call(const Envelope& request, Session& session);

  ParseLimits limits_;
  std::map<std::string, Method, std::less<>> methods_;  // nodes stay put: calls point at them
  std::vector<const MethodInfo*> order_;
  std::string operators_ = "root and jointd's own user";
  std::atomic<std::uint64_t> requests_{0};
  std::atomic<std::uint64_t> errors_{0};
  std::mutex callers_;  // serializes handle() and the exchanges' poll()
};

}  // namespace jointd::control
