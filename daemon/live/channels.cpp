#include "live/channels.hpp"

#include <jointd/settings/fields.hpp>

namespace jointd::live {

using Json = nlohmann::json;

namespace {

Json number() {
  return Json{{"type", "number"}};
}
Json integer() {
  return Json{{"type", "integer"}};
}
Json string() {
  return Json{{"type", "string"}};
}
Json object(Json properties) {
  return Json{{"type", "object"}, {"properties", std::move(properties)}};
}
Json array_of(Json items) {
  return Json{{"type", "array"}, {"items", std::move(items)}};
}

Json joints_schema() {
  Json joint = object({{"name", string()},
                       {"q", number()},
                       {"q_des", number()},
                       {"q_cmd", number()},
                       {"error", number()},
                       {"correction", number()},
                       {"command", number()}});
  joint["description"] =
      "q measured, q_des the motion's set-point, correction the learned one, q_cmd = q_des + "
      "correction (what the joint's loop aims at), error = q_des - q (rad); command the "
      "actuator's (V for a DC motor, rad for a servo)";
  return object({{"time_s", number()},
                 {"tick", integer()},
                 {"phase", number()},
                 {"joints", array_of(std::move(joint))}});
}

Json cycles_schema() {
  return object({{"cycle", integer()},
                 {"end_time_s", number()},
                 {"max_tilt_deg", number()},
                 {"min_height_m", number()},
                 {"joints", array_of(object({{"name", string()},
                                             {"rms_deg", number()},
                                             {"max_deg", number()},
                                             {"learning_frozen", Json{{"type", "boolean"}}}}))}});
}

// Foxglove's well-known foxglove.Log (its JSON Schema, trimmed of descriptions).
Json log_schema() {
  return Json{{"title", "foxglove.Log"},
              {"type", "object"},
              {"properties",
               {{"timestamp", object({{"sec", integer()}, {"nsec", integer()}})},
                {"level", Json{{"type", "integer"}, {"enum", {0, 1, 2, 3, 4, 5}}}},
                {"message", string()},
                {"name", string()},
                {"file", string()},
                {"line", Json{{"type", "integer"}, {"minimum", 0}}}}}};
}

Json health_schema() {
  return object({{"time_s", number()},
                 {"drives", string()},
                 {"ticks", integer()},
                 {"overruns", integer()},
                 {"missed_periods", integer()},
                 {"telemetry_dropped", integer()},
                 {"invalid_joint_samples", integer()},
                 {"non_finite_faults", integer()},
                 {"backend", Json{{"type", "object"}}},
                 {"boards", array_of(object({{"board", integer()},
                                             {"online", Json{{"type", "boolean"}}},
                                             {"armed", Json{{"type", "boolean"}}},
                                             {"fault_bits", integer()},
                                             {"stale_ticks", integer()},
                                             {"frames_lost", integer()}}))}});
}

}  // namespace

const std::vector<ChannelDescriptor>& channels() {
  static const std::vector<ChannelDescriptor> list{
      {"/jointd/joints", "jointd.Joints", joints_schema().dump()},
      {"/jointd/cycles", "jointd.Cycle", cycles_schema().dump()},
      {"/jointd/log", "foxglove.Log", log_schema().dump()},
      {"/jointd/health", "jointd.Health", health_schema().dump()},
  };
  return list;
}

std::string joints_message(const core::TelemetryRow& row, std::span<const std::string> names) {
  Json joints = Json::array();
  for (std::size_t j = 0; j < row.joint_count && j < names.size(); ++j) {
    const core::JointSample& s = row.joints[j];
    joints.push_back(Json{{"name", names[j]},
                          {"q", s.measured},
                          {"q_des", s.desired},
                          {"q_cmd", s.desired + s.correction},
                          {"error", s.desired - s.measured},
                          {"correction", s.correction},
                          {"command", s.command}});
  }
  return Json{{"time_s", row.time}, {"tick", row.tick}, {"phase", row.phase}, {"joints", joints}}
      .dump();
}

std::string cycle_message(const core::CycleRecord& record, std::span<const std::string> names) {
  Json joints = Json::array();
  for (std::size_t j = 0; j < record.joint_count && j < names.size(); ++j) {
    joints.push_back(Json{{"name", names[j]},
                          {"rms_deg", settings::degrees(record.rms[j])},
                          {"max_deg", settings::degrees(record.max_abs[j])},
                          {"learning_frozen", ((record.learning_frozen >> j) & 1U) != 0}});
  }
  return Json{{"cycle", record.cycle},
              {"end_time_s", record.end_time},
              {"max_tilt_deg", settings::degrees(record.max_tilt)},
              {"min_height_m", record.min_height},
              {"joints", joints}}
      .dump();
}

std::string log_message(const LogLine& line) {
  constexpr std::int64_t kNanosPerSecond = 1'000'000'000;
  return Json{{"timestamp",
               {{"sec", line.unix_ns / kNanosPerSecond}, {"nsec", line.unix_ns % kNanosPerSecond}}},
              {"level", static_cast<int>(line.level)},
              {"message", line.message},
              {"name", line.name},
              {"file", line.file},
              {"line", line.line}}
      .dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::string health_message(const nlohmann::json& stats) {
  Json health = Json::object();
  for (const char* key :
       {"time_s", "drives", "ticks", "overruns", "missed_periods", "telemetry_dropped",
        "invalid_joint_samples", "non_finite_faults", "backend", "boards"}) {
    if (stats.contains(key)) health[key] = stats[key];
  }
  return health.dump();
}

}  // namespace jointd::live
