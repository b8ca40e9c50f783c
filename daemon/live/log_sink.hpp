// An spdlog sink that publishes every log line on /jointd/log as foxglove.Log, while a client is
// subscribed to it. Installed beside the daemon's console sink for the server's lifetime.
#pragma once

#include <spdlog/sinks/base_sink.h>

#include <mutex>

#include "live/foxglove_server.hpp"

namespace jointd::live {

class LogSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  explicit LogSink(FoxgloveServer& server) : server_(server) {}

 protected:
  void sink_it_(const spdlog::details::log_msg& message) override;
  void flush_() override {}

 private:
  FoxgloveServer& server_;
};

}  // namespace jointd::live
