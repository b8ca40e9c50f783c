// An spdlog sink for the live view's /jointd/log (foxglove.Log): every log line goes to the
// Foxglove server at once while a client subscribes to it, and, while a recording runs, into a
// queue the main thread takes to the recording (stamped there with the loop's time, so log times
// never go back in the file). Lines come from any thread but the RT one, which does not log; the
// queue is bounded and counts what it loses. Installed beside the daemon's console sink.
#pragma once

#include <spdlog/sinks/base_sink.h>

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <string>
#include <vector>

#include "live/foxglove_server.hpp"

namespace jointd::live {

class LogSink final : public spdlog::sinks::base_sink<std::mutex> {
 public:
  // Lines a recording keeps between two takes; more are lost (counted).
  static constexpr std::size_t kMaxQueued = 4096;

  // `server` (null without one) gets the lines live; `recording` queues them for take_recorded().
  LogSink(FoxgloveServer* server, bool recording) : server_(server), recording_(recording) {}

  // The main thread: the encoded foxglove.Log messages queued since the last take, in order.
  std::vector<std::string> take_recorded();
  // The main thread: the recording has ended, queue no more. Returns the lines lost in all.
  std::uint64_t stop_recording();

 protected:
  void sink_it_(const spdlog::details::log_msg& message) override;
  void flush_() override {}

 private:
  FoxgloveServer* server_;
  std::atomic<bool> recording_;
  std::mutex queue_mutex_;  // between the logging threads and the main thread's take
  std::vector<std::string> queued_;
  std::uint64_t lost_ = 0;
};

}  // namespace jointd::live
