#include "control/dispatcher.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include <exception>
#include <stdexcept>

namespace jointd::control {

namespace {

// Runs `step` and turns what it throws into the error answer a client can act on.
template <class Step>
std::optional<Json> answer_of(const Json& id, Step&& step) {
  try {
    std::optional<Json> result = step();
    if (!result) return std::nullopt;
    return result_message(id, std::move(*result));
  } catch (const RpcError& e) {
    return error_message(id, e);
  } catch (const std::exception& e) {
    return error_message(id, RpcError(kInternalError, fmt::format("internal error: {}", e.what())));
  }
}

bool is_error(const Json& message) {
  return message.contains("error");
}

}  // namespace

std::string peer_name(const Peer& peer) {
  return peer.name.empty() ? fmt::format("uid {} pid {}", peer.uid, peer.pid) : peer.name;
}

const char* access_name(Access access) noexcept {
  return access == Access::kOperator ? "operator" : "read-only";
}

void Dispatcher::add(MethodInfo info, Handler handler) {
  const auto [slot, added] = methods_.try_emplace(info.name);
  if (!added) throw std::logic_error("control method registered twice: " + info.name);
  slot->second = Method{std::move(info), std::move(handler)};
  order_.push_back(&slot->second.info);
}

Exchange Dispatcher::handle(std::string_view line, Session& session) {
  const std::lock_guard lock(callers_);
  Exchange exchange;
  exchange.errors_ = &errors_;
  exchange.callers_ = &callers_;
  ParsedLine parsed;
  try {
    parsed = parse_line(line, limits_);
  } catch (const std::exception& e) {
    // Only resource exhaustion gets here; the line is answered like any other failure.
    Exchange::Call call;
    call.message = error_message(nullptr, RpcError(kInternalError, e.what()));
    exchange.calls_.push_back(std::move(call));
    errors_.fetch_add(1, std::memory_order_relaxed);
    return exchange;
  }
  exchange.batch_ = parsed.batch;
  for (const Envelope& request : parsed.requests) {
    requests_.fetch_add(1, std::memory_order_relaxed);
    Exchange::Call call = start_call(request, session);
    if (call.message) {
      if (is_error(*call.message)) errors_.fetch_add(1, std::memory_order_relaxed);
      Exchange::audit(call);
    }
    exchange.calls_.push_back(std::move(call));
  }
  return exchange;
}

void Exchange::audit(const Call& call) {
  if (call.method == nullptr) return;
  const MethodInfo& method = *call.method;
  const Json& message = *call.message;
  if (is_error(message)) {
    spdlog::info("control: {} {} not done ({}): {}", peer_name(call.peer), method.name,
                 message["error"]["code"].get<int>(),
                 message["error"]["message"].get<std::string>());
    return;
  }
  const Json& result = message["result"];
  std::string what;
  try {
    what = method.audit
               ? method.audit(call.params, result)
               : fmt::format("params {}, result {}", serialize(call.params), serialize(result));
  } catch (const std::exception& e) {
    what = fmt::format("result {} ({})", serialize(result), e.what());  // a formatter's bug
  }
  spdlog::info("control: {} {}: {}", peer_name(call.peer), method.name, what);
}

bool Exchange::poll() {
  std::unique_lock<std::mutex> lock;
  if (callers_ != nullptr) lock = std::unique_lock(*callers_);
  bool done = true;
  for (Call& call : calls_) {
    if (call.message) continue;
    call.message = answer_of(call.id, call.pending);
    if (!call.message) {
      done = false;
      continue;
    }
    call.pending = nullptr;
    if (is_error(*call.message) && errors_ != nullptr) {
      errors_->fetch_add(1, std::memory_order_relaxed);
    }
    audit(call);
  }
  return done;
}

void Exchange::abandon() {
  std::unique_lock<std::mutex> lock;
  if (callers_ != nullptr) lock = std::unique_lock(*callers_);
  for (Call& call : calls_) {
    if (call.message || call.method == nullptr) continue;
    spdlog::info("control: {} {}: params {}; the connection closed before its answer",
                 peer_name(call.peer), call.method->name, serialize(call.params));
  }
  calls_.clear();
}

std::string Exchange::response() const {
  Json answers = Json::array();
  for (const Call& call : calls_) {
    if (!call.notification && call.message) answers.push_back(*call.message);
  }
  if (answers.empty()) return {};
  return serialize(batch_ ? answers : answers.front());
}

// Not a request at all; else the method, who may call it, then its params; then its handler.
Exchange::Call Dispatcher::start_call(const Envelope& request, Session& session) {
  const Peer& peer = session.peer();
  Exchange::Call call;
  call.id = request.id;
  call.notification = request.notification;
  const auto found = methods_.find(request.method);
  if (request.error && request.error->code() != kInvalidParams) {
    call.message = error_message(request.id, *request.error);
  } else if (found == methods_.end()) {
    call.message = error_message(
        request.id, RpcError(kMethodNotFound, fmt::format("no method \"{}\" (\"methods\" lists "
                                                          "them)",
                                                          request.method)));
  } else if (found->second.info.access == Access::kOperator && peer.access != Access::kOperator) {
    spdlog::warn("control: {} refused {}: read-only peer", peer_name(peer), request.method);
    call.message = error_message(
        request.id,
        RpcError(
            kNotPermitted,
            fmt::format("{} is for operators ({}); {} may only read", request.method, operators_,
                        peer.name.empty() ? fmt::format("uid {}", peer.uid) : peer.name),
            Json{{"needs", access_name(Access::kOperator)}}));
  } else if (request.error) {
    call.message = error_message(request.id, *request.error);
  } else {
    const Method& method = found->second;
    if (method.info.access == Access::kOperator && method.info.audit_each_call) {
      call.method = &method.info;
      call.peer = peer;
      call.params = request.params;
    }
    call.message = answer_of(request.id, [&]() -> std::optional<Json> {
      const Params params(request.params);
      Reply reply = method.handler(params, session);
      if (reply.result_) return std::move(reply.result_);
      call.pending = std::move(reply.poll_);
      return std::nullopt;
    });
  }
  return call;
}

}  // namespace jointd::control
