// The Foxglove WebSocket server (protocol foxglove.websocket.v1, docs/live-view.md) on a thread
// of its own at normal priority; the RT thread never meets it. The main thread hands it messages
// with publish(); each client has a bounded queue, so a slow or stuck client loses messages
// (counted) and never holds up the publisher or the other clients. At most max_clients at once;
// one more is closed with a reason. Advertised: serverInfo (json encoding; the capabilities
// `parameters` and `parametersSubscribe` when serving parameters), the channels on connect; a
// client subscribes and unsubscribes; data goes out as binary messageData frames (opcode 1,
// subscription id u32 LE, receive time u64 ns LE, payload). Parameters (getParameters,
// setParameters, subscribeParameterUpdates, unsubscribeParameterUpdates) go to a ParameterStore;
// setParameters only with daemon.foxglove.parameters: write.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "live/channels.hpp"
#include "live/live_settings.hpp"
#include "live/parameters.hpp"

namespace jointd::live {

struct ServerCounters {
  std::uint64_t clients_accepted = 0;
  std::uint64_t clients_refused = 0;   // over max_clients
  std::uint64_t messages_dropped = 0;  // a client's queue was full
  std::uint64_t clients = 0;           // connected now
};

class FoxgloveServer {
 public:
  // Binds `settings.listen`; throws std::runtime_error naming the address when it cannot.
  FoxgloveServer(const FoxgloveSettings& settings, std::vector<ChannelDescriptor> channels);
  ~FoxgloveServer();
  FoxgloveServer(const FoxgloveServer&) = delete;
  FoxgloveServer& operator=(const FoxgloveServer&) = delete;

  void start();
  // Closes every connection and joins the thread; publish() is a no-op afterwards.
  void stop();

  // Any thread but the RT one: `payload` on `channel` to the clients subscribed to it, stamped
  // `timestamp_ns` (ns since the Unix epoch).
  void publish(std::uint32_t channel, std::uint64_t timestamp_ns, std::string payload);
  // Before start(): `payload` goes to every new subscription to `channel` as it is made (a latched
  // message, e.g. /robot_description, that a client needs once, whenever it comes).
  void latch(std::uint32_t channel, std::string payload);
  // Before start(): answer Foxglove's parameter requests from `store` (it must outlive the
  // server's thread); without it no parameters are advertised.
  void serve_parameters(ParameterStore& store);
  // Any thread: `parameters` (Foxglove Parameter objects) changed; sent to the clients
  // subscribed to their names.
  void parameters_changed(nlohmann::json parameters);
  // Whether a client is subscribed to `channel` (so the publisher may skip encoding).
  bool subscribed(std::uint32_t channel) const noexcept;

  std::uint16_t port() const noexcept;
  ServerCounters counters() const;
  nlohmann::json stats() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Nanoseconds since the Unix epoch, now.
std::uint64_t unix_now_ns() noexcept;

}  // namespace jointd::live
