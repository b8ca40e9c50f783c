#include "live/foxglove_server.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <pthread.h>
#include <spdlog/spdlog.h>

#include <array>
#include <atomic>
#include <boost/asio.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/websocket.hpp>
#include <chrono>
#include <deque>
#include <functional>
#include <map>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include "control/request_poller.hpp"

namespace jointd::live {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;
using tcp = asio::ip::tcp;
using Json = nlohmann::json;

namespace {

constexpr const char* kSubprotocol = "foxglove.websocket.v1";
constexpr const char* kServerName = "jointd";
constexpr std::uint8_t kMessageDataOpcode = 0x01;
// Publishes waiting for the server's thread; beyond it (the thread starved) they are dropped.
constexpr std::size_t kPendingLimit = 4096;
// A client sends subscriptions, never much: a longer message is refused and closes it.
constexpr std::size_t kMaxClientMessageBytes = 1 << 20;
// Parameter requests of one client waiting for their answers (a set waits for the RT thread's
// acknowledgement); one more is refused with a status.
constexpr std::size_t kMaxPendingParameterRequests = 16;
enum StatusLevel { kInfo = 0, kWarning = 1, kError = 2 };

// The 13 bytes before a messageData payload.
std::string message_data_header(std::uint32_t subscription, std::uint64_t timestamp_ns) {
  std::string head(1 + 4 + 8, '\0');
  head[0] = static_cast<char>(kMessageDataOpcode);
  for (int i = 0; i < 4; ++i) head[1 + i] = static_cast<char>((subscription >> (8 * i)) & 0xFF);
  for (int i = 0; i < 8; ++i) head[5 + i] = static_cast<char>((timestamp_ns >> (8 * i)) & 0xFF);
  return head;
}

bool offers_subprotocol(const http::request<http::string_body>& request) {
  const auto offered = request[http::field::sec_websocket_protocol];
  return offered.find(kSubprotocol) != beast::string_view::npos;
}

}  // namespace

std::uint64_t unix_now_ns() noexcept {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

std::optional<Endpoint> parse_endpoint(std::string_view text) {
  const std::size_t colon = text.rfind(':');
  if (colon == std::string_view::npos || colon == 0 || colon + 1 == text.size()) return {};
  std::string_view address = text.substr(0, colon);
  if (address.front() == '[' && address.back() == ']') {
    address = address.substr(1, address.size() - 2);
  }
  unsigned port = 0;
  for (const char c : text.substr(colon + 1)) {
    if (c < '0' || c > '9') return {};
    port = port * 10 + static_cast<unsigned>(c - '0');
    if (port > 65535) return {};
  }
  boost::system::error_code error;
  asio::ip::make_address(std::string(address), error);
  if (error) return {};
  return Endpoint{std::string(address), static_cast<std::uint16_t>(port)};
}

struct FoxgloveServer::Impl {
  class Session;

  struct Pending {
    std::uint32_t channel;
    std::uint64_t timestamp_ns;
    std::shared_ptr<const std::string> payload;
  };

  Impl(const FoxgloveSettings& s, std::vector<ChannelDescriptor> c)
      : settings(s),
        channels(std::move(c)),
        acceptor(io),
        subscribers(channels.size()),
        latched(channels.size()) {
    const std::optional<Endpoint> endpoint = parse_endpoint(settings.listen);
    if (!endpoint) {
      throw std::runtime_error(
          fmt::format("daemon.foxglove.listen '{}' is not address:port", settings.listen));
    }
    try {
      const tcp::endpoint at(asio::ip::make_address(endpoint->address), endpoint->port);
      acceptor.open(at.protocol());
      acceptor.set_option(tcp::acceptor::reuse_address(true));
      acceptor.bind(at);
      acceptor.listen();
    } catch (const boost::system::system_error& e) {
      throw std::runtime_error(
          fmt::format("cannot listen on {} for Foxglove: {}", settings.listen, e.code().message()));
    }
  }

  void accept();
  void flush();
  Json server_info() const;
  Json advertise() const;

  FoxgloveSettings settings;
  std::vector<ChannelDescriptor> channels;
  asio::io_context io;
  tcp::acceptor acceptor;
  std::thread thread;
  std::set<std::shared_ptr<Session>> sessions;              // the server's thread only
  std::vector<std::atomic<std::uint32_t>> subscribers;      // per channel, over every client
  std::vector<std::shared_ptr<const std::string>> latched;  // per channel; set before start()
  ParameterStore* parameters = nullptr;                     // set before start()

  std::mutex pending_mutex;
  std::deque<Pending> pending;
  bool flush_posted = false;
  bool stopped = false;

  std::atomic<std::uint64_t> clients_accepted{0};
  std::atomic<std::uint64_t> clients_refused{0};
  std::atomic<std::uint64_t> messages_dropped{0};
  std::atomic<std::uint64_t> clients{0};
};

class FoxgloveServer::Impl::Session : public std::enable_shared_from_this<Session> {
 public:
  Session(Impl& server, tcp::socket socket, std::uint64_t number)
      : server_(server),
        ws_(std::move(socket)),
        parameter_poller_(server.io.get_executor()),
        number_(number) {
    beast::error_code error;
    const tcp::endpoint remote = ws_.next_layer().remote_endpoint(error);
    address_ = error ? std::string("unknown address")
                     : fmt::format("{}:{}", remote.address().to_string(), remote.port());
  }

  // A completion handler that keeps the session alive and calls `handler` on it.
  template <class Handler>
  auto bind(Handler handler) {
    return [self = shared_from_this(), handler](beast::error_code error, std::size_t bytes) {
      ((*self).*handler)(error, bytes);
    };
  }

  void start() {
    http::async_read(ws_.next_layer(), buffer_, request_, bind(&Session::on_request));
  }

  // The payload on `channel` for each of this client's subscriptions to it, unless its queue is
  // full (then dropped and counted).
  void deliver(const Pending& message) {
    for (const auto& [subscription, channel] : subscriptions_) {
      if (channel != message.channel) continue;
      if (queue_.size() >= server_.settings.queue_messages) {
        server_.messages_dropped.fetch_add(1, std::memory_order_relaxed);
        ++dropped_;
        continue;
      }
      queue_.push_back(
          {true, message_data_header(subscription, message.timestamp_ns), message.payload});
    }
    write_next();
  }

  // The changed parameters this client subscribed to, as one parameterValues.
  void parameters_changed(const Json& parameters) {
    Json wanted = Json::array();
    for (const Json& p : parameters) {
      if (parameter_subscriptions_.count(p.at("name").get<std::string>()) != 0) wanted.push_back(p);
    }
    if (!wanted.empty()) send_text(Json{{"op", "parameterValues"}, {"parameters", wanted}});
  }

  void close_now() {
    beast::error_code ignored;
    ws_.next_layer().shutdown(tcp::socket::shutdown_both, ignored);
    ws_.next_layer().close(ignored);
  }

 private:
  struct Outgoing {
    bool binary;
    std::string head;                            // the whole text, or the binary header
    std::shared_ptr<const std::string> payload;  // binary only
  };

  void on_request(beast::error_code error, std::size_t /*bytes*/) {
    if (error || !websocket::is_upgrade(request_)) return end("not a WebSocket upgrade");
    const bool subprotocol = offers_subprotocol(request_);
    ws_.set_option(websocket::stream_base::decorator([subprotocol](websocket::response_type& r) {
      r.set(http::field::server, kServerName);
      if (subprotocol) r.set(http::field::sec_websocket_protocol, kSubprotocol);
    }));
    ws_.read_message_max(kMaxClientMessageBytes);
    ws_.async_accept(request_,
                     [self = shared_from_this()](beast::error_code e) { self->on_accept(e); });
  }

  void on_accept(beast::error_code error) {
    if (error) return end(error.message());
    if (server_.clients.load(std::memory_order_relaxed) >= server_.settings.max_clients) {
      server_.clients_refused.fetch_add(1, std::memory_order_relaxed);
      spdlog::warn("foxglove: client {} refused: {} clients at most (daemon.foxglove.max_clients)",
                   endpoint(), server_.settings.max_clients);
      const std::string reason =
          fmt::format("jointd serves at most {} Foxglove clients", server_.settings.max_clients);
      ws_.async_close(websocket::close_reason(websocket::close_code::try_again_later, reason),
                      [self = shared_from_this()](beast::error_code) { self->end({}); });
      return;
    }
    accepted_ = true;
    server_.clients_accepted.fetch_add(1, std::memory_order_relaxed);
    server_.clients.fetch_add(1, std::memory_order_relaxed);
    spdlog::info("foxglove: client {} connected", endpoint());
    send_text(server_.server_info());
    send_text(server_.advertise());
    read_next();
  }

  void read_next() { ws_.async_read(incoming_, bind(&Session::on_read)); }

  void on_read(beast::error_code error, std::size_t /*bytes*/) {
    if (error) return end(error == websocket::error::closed ? "closed" : error.message());
    const std::string text = beast::buffers_to_string(incoming_.data());
    incoming_.consume(incoming_.size());
    if (ws_.got_text()) handle(text);
    read_next();
  }

  void handle(const std::string& text) {
    const Json message = Json::parse(text, nullptr, false);
    if (!message.is_object() || !message.contains("op") || !message["op"].is_string()) {
      return status(2, "expected a JSON object with an \"op\"");
    }
    const std::string op = message["op"];
    try {
      if (op == "subscribe") {
        for (const Json& s : message.at("subscriptions")) subscribe(s.at("id"), s.at("channelId"));
      } else if (op == "unsubscribe") {
        for (const Json& id : message.at("subscriptionIds")) unsubscribe(id);
      } else if (server_.parameters != nullptr && op == "getParameters") {
        get_parameters(message.at("parameterNames"), message.value("id", Json()));
      } else if (server_.parameters != nullptr && op == "setParameters") {
        set_parameters(message.at("parameters"), message.value("id", Json()));
      } else if (server_.parameters != nullptr && op == "subscribeParameterUpdates") {
        subscribe_parameters(message.at("parameterNames"));
      } else if (server_.parameters != nullptr && op == "unsubscribeParameterUpdates") {
        unsubscribe_parameters(message.at("parameterNames"));
      } else {
        status(1, fmt::format("jointd does not support the \"{}\" operation", op));
      }
    } catch (const Json::exception& e) {
      status(2, fmt::format("malformed \"{}\": {}", op, e.what()));
    }
  }

  void subscribe(std::uint32_t id, std::uint32_t channel) {
    if (channel >= server_.channels.size()) {
      return status(2, fmt::format("no channel {} (subscription {})", channel, id));
    }
    if (!subscriptions_.emplace(id, channel).second) {
      return status(2, fmt::format("subscription {} exists already", id));
    }
    server_.subscribers[channel].fetch_add(1, std::memory_order_relaxed);
    if (server_.latched[channel]) {
      queue_.push_back({true, message_data_header(id, unix_now_ns()), server_.latched[channel]});
      write_next();
    }
  }

  void unsubscribe(std::uint32_t id) {
    const auto found = subscriptions_.find(id);
    if (found == subscriptions_.end()) return status(1, fmt::format("no subscription {}", id));
    server_.subscribers[found->second].fetch_sub(1, std::memory_order_relaxed);
    subscriptions_.erase(found);
  }

  void get_parameters(const Json& names, const Json& id) {
    await_parameters(server_.parameters->get(names.get<std::vector<std::string>>(), client()),
                     [this, id](ParameterAnswer answer) {
                       for (const std::string& problem : answer.problems) status(kWarning, problem);
                       send_parameter_values(std::move(answer.parameters), id);
                     });
  }

  // Foxglove's spec has no error reply for a set: a refused one is a status (level error) with
  // the reason, and the reply (with an id) carries the value unchanged.
  void set_parameters(const Json& parameters, const Json& id) {
    if (!server_.settings.parameters_writable()) {
      std::vector<std::string> names;
      for (const Json& p : parameters) names.push_back(p.at("name").get<std::string>());
      spdlog::warn(
          "foxglove: client {} refused setParameters ({}): daemon.foxglove.parameters is "
          "{}",
          endpoint(), fmt::join(names, ", "), server_.settings.parameters);
      status(kError, fmt::format("jointd refuses to set parameters: daemon.foxglove.parameters is "
                                 "\"{}\"; \"write\" allows it (operator access, every change "
                                 "logged)",
                                 server_.settings.parameters));
      if (!id.is_null()) get_parameters(Json(names), id);
      return;
    }
    await_parameters(server_.parameters->set(parameters, client()),
                     [this, id](ParameterAnswer answer) {
                       for (const std::string& problem : answer.problems) status(kError, problem);
                       if (!id.is_null()) send_parameter_values(std::move(answer.parameters), id);
                     });
  }

  // Empty: every parameter there is (the spec's "all currently known").
  void subscribe_parameters(const Json& names) {
    if (!names.empty()) {
      for (const Json& name : names) parameter_subscriptions_.insert(name.get<std::string>());
      return;
    }
    await_parameters(server_.parameters->get({}, client()), [this](ParameterAnswer answer) {
      for (const Json& p : answer.parameters) {
        parameter_subscriptions_.insert(p.at("name").get<std::string>());
      }
    });
  }

  void unsubscribe_parameters(const Json& names) {
    if (names.empty()) parameter_subscriptions_.clear();
    for (const Json& name : names) parameter_subscriptions_.erase(name.get<std::string>());
  }

  void send_parameter_values(Json parameters, const Json& id) {
    Json message{{"op", "parameterValues"}, {"parameters", std::move(parameters)}};
    if (!id.is_null()) message["id"] = id;
    send_text(message);
  }

  // Tries `poll` now, then polls it (control/request_poller.hpp) until it answers, and calls
  // `done` with the answer: this thread never waits for the RT thread.
  void await_parameters(ParameterPoll poll, std::function<void(ParameterAnswer)> done) {
    if (std::optional<ParameterAnswer> answer = answer_of(poll)) return done(std::move(*answer));
    if (parameter_poller_.waiting() >= kMaxPendingParameterRequests) {
      return status(kError, fmt::format("more than {} parameter requests waiting; not taking "
                                        "another",
                                        kMaxPendingParameterRequests));
    }
    // Held weakly: the session is the server's until end(), which drops the poll.
    parameter_poller_.add(
        [weak = weak_from_this(), poll = std::move(poll), done = std::move(done)] {
          const auto self = weak.lock();
          if (!self || self->ended_) return true;
          std::optional<ParameterAnswer> answer = answer_of(poll);
          if (answer) done(std::move(*answer));
          return answer.has_value();
        });
  }

  // A store's failure (a bug) answers its request, not the server's thread.
  static std::optional<ParameterAnswer> answer_of(const ParameterPoll& poll) {
    try {
      return poll();
    } catch (const std::exception& e) {
      return ParameterAnswer{Json::array(), {fmt::format("internal error: {}", e.what())}};
    }
  }

  void status(int level, const std::string& message) {
    send_text(Json{{"op", "status"}, {"level", level}, {"message", message}});
  }

  void send_text(const Json& message) {
    queue_.push_back({false, message.dump(), nullptr});
    write_next();
  }

  void write_next() {
    if (writing_ || queue_.empty() || ended_) return;
    writing_ = true;
    const Outgoing& next = queue_.front();
    if (next.binary) {
      ws_.binary(true);
      const std::array<asio::const_buffer, 2> buffers{asio::buffer(next.head),
                                                      asio::buffer(*next.payload)};
      ws_.async_write(buffers, bind(&Session::on_write));
    } else {
      ws_.text(true);
      ws_.async_write(asio::buffer(next.head), bind(&Session::on_write));
    }
  }

  void on_write(beast::error_code error, std::size_t /*bytes*/) {
    writing_ = false;
    if (error) return end(error.message());
    queue_.pop_front();
    write_next();
  }

  // The session's last act: its subscriptions no longer counted, the server lets go of it.
  void end(const std::string& why) {
    if (ended_) return;
    ended_ = true;
    for (const auto& [id, channel] : subscriptions_) {
      server_.subscribers[channel].fetch_sub(1, std::memory_order_relaxed);
    }
    subscriptions_.clear();
    parameter_poller_.cancel();  // abandoned: the log says so for a set still waiting
    if (accepted_) {
      server_.clients.fetch_sub(1, std::memory_order_relaxed);
      spdlog::info("foxglove: client {} gone ({}), {} messages lost to a full queue", endpoint(),
                   why, dropped_);
    }
    close_now();
    server_.sessions.erase(shared_from_this());
  }

  std::string endpoint() const { return fmt::format("#{} ({})", number_, address_); }
  // The client in the control log's audit lines.
  std::string client() const { return fmt::format("foxglove client {}", address_); }

  Impl& server_;
  websocket::stream<tcp::socket> ws_;
  control::RequestPoller parameter_poller_;  // parameter requests waiting for their answers
  std::uint64_t number_;
  std::string address_;  // the client's address:port
  beast::flat_buffer buffer_;
  http::request<http::string_body> request_;
  beast::flat_buffer incoming_;
  std::map<std::uint32_t, std::uint32_t> subscriptions_;  // subscription id → channel
  std::deque<Outgoing> queue_;
  std::set<std::string> parameter_subscriptions_;
  std::uint64_t dropped_ = 0;
  bool writing_ = false;
  bool accepted_ = false;
  bool ended_ = false;
};

void FoxgloveServer::Impl::accept() {
  acceptor.async_accept([this](beast::error_code error, tcp::socket socket) {
    if (error) return;  // closed by stop()
    static std::uint64_t next_number = 0;
    auto session = std::make_shared<Session>(*this, std::move(socket), ++next_number);
    sessions.insert(session);
    session->start();
    accept();
  });
}

void FoxgloveServer::Impl::flush() {
  std::deque<Pending> batch;
  {
    const std::lock_guard lock(pending_mutex);
    batch.swap(pending);
    flush_posted = false;
  }
  // A copy: a session that fails while writing leaves the set.
  const std::vector<std::shared_ptr<Session>> now(sessions.begin(), sessions.end());
  for (const Pending& message : batch) {
    for (const auto& session : now) session->deliver(message);
  }
}

Json FoxgloveServer::Impl::server_info() const {
  Json capabilities = Json::array();
  if (parameters != nullptr) capabilities = {"parameters", "parametersSubscribe"};
  return Json{{"op", "serverInfo"},
              {"name", kServerName},
              {"capabilities", std::move(capabilities)},
              {"supportedEncodings", {"json"}},
              {"metadata", Json::object()}};
}

Json FoxgloveServer::Impl::advertise() const {
  Json list = Json::array();
  for (std::size_t id = 0; id < channels.size(); ++id) {
    list.push_back(Json{{"id", id},
                        {"topic", channels[id].topic},
                        {"encoding", "json"},
                        {"schemaName", channels[id].schema_name},
                        {"schema", channels[id].schema},
                        {"schemaEncoding", "jsonschema"}});
  }
  return Json{{"op", "advertise"}, {"channels", std::move(list)}};
}

FoxgloveServer::FoxgloveServer(const FoxgloveSettings& settings,
                               std::vector<ChannelDescriptor> channels)
    : impl_(std::make_unique<Impl>(settings, std::move(channels))) {}

FoxgloveServer::~FoxgloveServer() {
  stop();
}

void FoxgloveServer::start() {
  impl_->accept();
  impl_->thread = std::thread([this] {
    pthread_setname_np(pthread_self(), "jointd-live");
    impl_->io.run();
  });
}

void FoxgloveServer::stop() {
  {
    const std::lock_guard lock(impl_->pending_mutex);
    if (impl_->stopped) return;
    impl_->stopped = true;
  }
  asio::post(impl_->io, [impl = impl_.get()] {
    beast::error_code ignored;
    impl->acceptor.close(ignored);
    for (const auto& session : impl->sessions) session->close_now();
  });
  if (impl_->thread.joinable()) impl_->thread.join();
  impl_->sessions.clear();
}

void FoxgloveServer::publish(std::uint32_t channel, std::uint64_t timestamp_ns,
                             std::string payload) {
  auto shared = std::make_shared<const std::string>(std::move(payload));
  const std::lock_guard lock(impl_->pending_mutex);
  if (impl_->stopped) return;
  if (impl_->pending.size() >= kPendingLimit) {
    impl_->messages_dropped.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  impl_->pending.push_back({channel, timestamp_ns, std::move(shared)});
  if (!impl_->flush_posted) {
    impl_->flush_posted = true;
    asio::post(impl_->io, [impl = impl_.get()] { impl->flush(); });
  }
}

void FoxgloveServer::latch(std::uint32_t channel, std::string payload) {
  impl_->latched.at(channel) = std::make_shared<const std::string>(std::move(payload));
}

void FoxgloveServer::serve_parameters(ParameterStore& store) {
  impl_->parameters = &store;
}

void FoxgloveServer::parameters_changed(Json parameters) {
  asio::post(impl_->io, [impl = impl_.get(), parameters = std::move(parameters)] {
    for (const auto& session : impl->sessions) session->parameters_changed(parameters);
  });
}

bool FoxgloveServer::subscribed(std::uint32_t channel) const noexcept {
  return channel < impl_->subscribers.size() &&
         impl_->subscribers[channel].load(std::memory_order_relaxed) > 0;
}

std::uint16_t FoxgloveServer::port() const noexcept {
  beast::error_code error;
  return impl_->acceptor.local_endpoint(error).port();
}

ServerCounters FoxgloveServer::counters() const {
  return ServerCounters{impl_->clients_accepted.load(), impl_->clients_refused.load(),
                        impl_->messages_dropped.load(), impl_->clients.load()};
}

Json FoxgloveServer::stats() const {
  const ServerCounters c = counters();
  return Json{{"clients", c.clients},
              {"clients_accepted", c.clients_accepted},
              {"clients_refused", c.clients_refused},
              {"messages_dropped", c.messages_dropped}};
}

}  // namespace jointd::live
