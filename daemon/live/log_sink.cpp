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
  if (!server_.subscribed(kLog)) return;
  LogLine line;
  line.unix_ns =
      std::chrono::duration_cast<std::chrono::nanoseconds>(message.time.time_since_epoch()).count();
  line.level = foxglove_level(message.level);
  line.message.assign(message.payload.data(), message.payload.size());
  line.name.assign(message.logger_name.data(), message.logger_name.size());
  if (message.source.filename != nullptr) line.file = message.source.filename;
  line.line = static_cast<std::uint32_t>(message.source.line);
  server_.publish(kLog, static_cast<std::uint64_t>(line.unix_ns), log_message(line));
}

}  // namespace jointd::live
