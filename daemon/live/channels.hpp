// The live view's channels, the one list of them (the WebSocket server advertises it; a recorder
// writes the same): topic, schema name and JSON Schema, and the encoders from the daemon's records
// to the JSON messages those schemas describe. Every message is JSON (`encoding: json`,
// `schemaEncoding: jsonschema`); angles are radians unless a key ends in _deg.
#pragma once

#include <nlohmann/json.hpp>

#include <cstdint>
#include <span>
#include <string>
#include <vector>

#include "core/control_loop.hpp"
#include "core/cycle_statistics.hpp"

namespace jointd::live {

// Indices into channels(); a channel's id on the wire is its index.
enum Channel : std::uint32_t { kJoints, kCycles, kLog, kHealth, kChannelCount };

struct ChannelDescriptor {
  std::string topic;
  std::string schema_name;
  std::string schema;  // JSON Schema text
};

const std::vector<ChannelDescriptor>& channels();

// foxglove.Log's levels.
enum class LogLevel : std::uint8_t { kUnknown, kDebug, kInfo, kWarning, kError, kFatal };

struct LogLine {
  std::int64_t unix_ns = 0;
  LogLevel level = LogLevel::kUnknown;
  std::string message;
  std::string name;  // the logger
  std::string file;
  std::uint32_t line = 0;
};

// /jointd/joints: one telemetry row, each joint by name.
std::string joints_message(const core::TelemetryRow& row, std::span<const std::string> names);
// /jointd/cycles: one finished cycle's RMS and largest error per joint.
std::string cycle_message(const core::CycleRecord& record, std::span<const std::string> names);
// /jointd/log: foxglove.Log.
std::string log_message(const LogLine& line);
// /jointd/health: the drives, the loop's and clock's counters and the boards, picked from the
// control socket's `stats` answer.
std::string health_message(const nlohmann::json& stats);

}  // namespace jointd::live
