#include "live/log_sink.hpp"

#include <chrono>
#include <string>

#include "live/channels.hpp"

namespace jointd::live {

namespace {

LogLevel foxglove_level(spdlog::level::level_enum level) {
  switch (level) {
    case spdlog::level::trace:
    case spdlog::level::debug:
      return LogLevel::kDebug;
    case spdlog::level::info:
      return LogLevel::kInfo;
    case spdlog::level::warn:
      return LogLevel::kWarning;
    case spdlog::level::err:
      return LogLevel::kError;
    case spdlog::level::critical:
      return LogLevel::kFatal;
    default:
      return LogLevel::kUnknown;
  }
}

}  // namespace

void LogSink::sink_it_(const spdlog::details::log_msg& message) {
  const bool live = server_ != nullptr && server_->subscribed(kLog);
  const bool recording = recording_.load(std::memory_order_relaxed);
  if (!live && !recording) return;
  LogLine line;
  line.unix_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(message.time.time_since_epoch()).count();
  line.level = foxglove_level(message.level);
  line.message.assign(message.payload.data(), message.payload.size());
  line.name.assign(message.logger_name.data(), message.logger_name.size());
  if (message.source.filename != nullptr) line.file = message.source.filename;
  line.line = static_cast<std::uint32_t>(message.source.line);
  std::string encoded = log_message(line);
  if (recording) {
    const std::lock_guard lock(queue_mutex_);
    if (queued_.size() < kMaxQueued) {
      queued_.push_back(encoded);
    } else {
      ++lost_;
    }
  }
  if (live) server_->publish(kLog, static_cast<std::uint64_t>(line.unix_ns), std::move(encoded));
}

std::vector<std::string> LogSink::take_recorded() {
  std::vector<std::string> taken;
  const std::lock_guard lock(queue_mutex_);
  taken.swap(queued_);
  return taken;
}

std::uint64_t LogSink::stop_recording() {
  recording_.store(false, std::memory_order_relaxed);
  const std::lock_guard lock(queue_mutex_);
  queued_.clear();
  return lost_;
}

}  // namespace jointd::live
