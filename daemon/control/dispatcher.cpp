#include "control/dispatcher.hpp"

#include <fmt/format.h>

#include <exception>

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

void Dispatcher::add(MethodInfo info, Handler handler) {
  handlers_[info.name] = std::move(handler);
  infos_.push_back(std::move(info));
}

Exchange Dispatcher::handle(std::string_view line, Session& session) {
  Exchange exchange;
  exchange.errors_ = &errors_;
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
  for (Envelope& request : parsed.requests) {
    requests_.fetch_add(1, std::memory_order_relaxed);
    Exchange::Call call;
    call.id = request.id;
    call.notification = request.notification && !request.error;
    if (request.error) {
      call.message = error_message(request.id, *request.error);
    } else if (const auto found = handlers_.find(request.method); found == handlers_.end()) {
      call.message = error_message(
          request.id, RpcError(kMethodNotFound, fmt::format("no method \"{}\" (\"methods\" lists "
                                                            "them)",
                                                            request.method)));
    } else {
      const Handler& handler = found->second;
      call.message = answer_of(request.id, [&]() -> std::optional<Json> {
        const Params params(request.params);
        Reply reply = handler(params, session);
        if (reply.result_) return std::move(reply.result_);
        call.pending = std::move(reply.poll_);
        return std::nullopt;
      });
    }
    if (call.message && is_error(*call.message)) errors_.fetch_add(1, std::memory_order_relaxed);
    exchange.calls_.push_back(std::move(call));
  }
  return exchange;
}

bool Exchange::poll() {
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
  }
  return done;
}

std::string Exchange::response() const {
  Json answers = Json::array();
  for (const Call& call : calls_) {
    if (!call.notification && call.message) answers.push_back(*call.message);
  }
  if (answers.empty()) return {};
  return serialize(batch_ ? answers : answers.front());
}

}  // namespace jointd::control
