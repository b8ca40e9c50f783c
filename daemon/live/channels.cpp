#include "live/channels.hpp"

#include <jointd/settings/fields.hpp>

#include <algorithm>
#include <type_traits>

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
  Json values{{"name", string()}};
  for (const char* value : core::kJointSampleNames) values[value] = number();
  Json joint = object(std::move(values));
  joint["description"] =
      "desired the motion's set-point, measured the joint's position, correction the learned "
      "one, commanded what the set-point law commanded (desired + correction clamped to the "
      "joint's range, through the recovery blend after a fault: what the joint's loop aimed "
      "at), error = desired - measured (rad); command the actuator's (V for a DC motor, rad for "
      "a servo)";
  Json foot = object(
      {{"name", string()}, {"valid", Json{{"type", "boolean"}}}, {"forces_n", array_of(number())}});
  foot["description"] =
      "a foot's load cells (the backend's FootInfo: their positions in the foot link's frame), "
      "each the normal force on the sole (N, >= 0); valid false while the sensor is stale or "
      "faulted";
  return object({{"time_s", number()},
                 {"tick", integer()},
                 {"phase", number()},
                 {"joints", array_of(std::move(joint))},
                 {"feet", array_of(std::move(foot))}});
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

// Foxglove's well-known foxglove.Log (its JSON Schema, trimmed of descriptions and of the
// optional message_id and lineage, which jointd does not send).
Json log_schema() {
  return Json{{"title", "foxglove.Log"},
              {"type", "object"},
              {"properties",
               {{"timestamp", object({{"sec", integer()}, {"nsec", integer()}})},
                {"level", Json{{"type", "integer"}, {"enum", {0, 1, 2, 3, 4, 5}}}},
                {"message", string()},
                {"name", string()},
                {"file", string()},
                {"line", Json{{"type", "integer"}, {"minimum", 0}}}}},
              {"required", {"timestamp", "level", "message", "name", "file", "line"}}};
}

// One stage's or controller's figures (core::StageSummary) with its name.
Json stage_figures_schema() {
  Json properties{{"name", string()}};
  settings::for_each_field<core::StageSummary>([&](const auto& field) {
    properties[std::string(field.key)] =
        std::is_floating_point_v<typename std::decay_t<decltype(field)>::value_type> ? number()
                                                                                     : integer();
  });
  return object(std::move(properties));
}

Json stage_timing_schema() {
  Json controller = stage_figures_schema();
  controller["properties"]["rate"] = string();
  controller["properties"]["instances"] = integer();
  Json schema = object({{"enabled", Json{{"type", "boolean"}}},
                        {"stages", array_of(stage_figures_schema())},
                        {"controllers", array_of(std::move(controller))}});
  schema["description"] =
      "where the loop's ticks spend their time since the start: each stage of the tick (read, "
      "balance, trajectory, motion, supervisor, velocity, write, advance, tick) and each "
      "controller plugin (all its instances in one tick), in us, and the times each took longer "
      "than its budget (daemon.stage_timing)";
  return schema;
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
                 {"stage_timing", stage_timing_schema()},
                 {"boards", array_of(object({{"board", integer()},
                                             {"online", Json{{"type", "boolean"}}},
                                             {"armed", Json{{"type", "boolean"}}},
                                             {"fault_bits", integer()},
                                             {"stale_ticks", integer()},
                                             {"frames_lost", integer()}}))}});
}

Json supervisor_schema() {
  Json schema = object({{"time_s", number()},
                        {"tick", integer()},
                        {"cycle", integer()},
                        {"joint", string()},
                        {"kind", string()},
                        {"value_deg", number()},
                        {"reference_deg", number()},
                        {"value_mm", number()},
                        {"reference_mm", number()},
                        {"delay_ticks", integer()},
                        {"confidence", number()},
                        {"count", integer()}});
  schema["description"] =
      "one decision of the learning supervisor: its kind (warmup_ended, rolled_back, "
      "rebaselined, frozen, relearning, guard_tripped_error, guard_tripped_tilt, guard_resumed, "
      "balance_held, balance_released, balance_slowed, slowed_down, sped_up, "
      "stabiliser_saturated, delay_estimated), "
      "the joint (empty for all), the motion cycle it concerns and the figures behind it: value "
      "and reference are a cycle's RMS and the best (roll-backs, freezes), |error| and max_error "
      "or the tilt and max_tilt (guard trips), in degrees; the balance guard's in mm: the support "
      "margin that set off a hold and the level it fell below, or the clean cycle's smallest "
      "margin of a release; count the roll-backs, rises, holds or clean cycles behind it, or a "
      "slow-down's halvings of the learning rate now; a learner's measured actuator delay in "
      "trajectory ticks and the correlation at it (delay_estimated, count its estimates)";
  return schema;
}

Json time_schema() {
  return Json{{"title", "time"},
              {"type", "object"},
              {"properties",
               {{"sec", Json{{"type", "integer"}, {"minimum", 0}}},
                {"nsec", Json{{"type", "integer"}, {"minimum", 0}, {"maximum", 999999999}}}}}};
}

// Foxglove's well-known foxglove.FrameTransforms (its JSON Schema, trimmed of descriptions).
Json frame_transforms_schema() {
  Json vector3 = object({{"x", number()}, {"y", number()}, {"z", number()}});
  vector3["title"] = "foxglove.Vector3";
  vector3["required"] = {"x", "y", "z"};
  Json quaternion = object({{"x", number()}, {"y", number()}, {"z", number()}, {"w", number()}});
  quaternion["title"] = "foxglove.Quaternion";
  quaternion["required"] = {"x", "y", "z", "w"};
  Json transform = object({{"timestamp", time_schema()},
                           {"parent_frame_id", string()},
                           {"child_frame_id", string()},
                           {"translation", std::move(vector3)},
                           {"rotation", std::move(quaternion)}});
  transform["title"] = "foxglove.FrameTransform";
  transform["required"] = {"timestamp", "parent_frame_id", "child_frame_id", "translation",
                           "rotation"};
  Json schema = object({{"transforms", array_of(std::move(transform))}});
  schema["title"] = "foxglove.FrameTransforms";
  schema["required"] = {"transforms"};
  return schema;
}

Json robot_description_schema() {
  Json schema = object({{"data", string()}});
  schema["description"] = "the robot's URDF, for Foxglove's 3D panel";
  return schema;
}

constexpr std::int64_t kNanosPerSecond = 1'000'000'000;

Json timestamp(std::int64_t unix_ns) {
  return Json{{"sec", unix_ns / kNanosPerSecond}, {"nsec", unix_ns % kNanosPerSecond}};
}

}  // namespace

const std::vector<ChannelDescriptor>& channels() {
  static const std::vector<ChannelDescriptor> list{
      {"/jointd/joints", "jointd.Joints", joints_schema().dump()},
      {"/jointd/cycles", "jointd.Cycle", cycles_schema().dump()},
      {"/jointd/log", "foxglove.Log", log_schema().dump()},
      {"/jointd/health", "jointd.Health", health_schema().dump()},
      {"/jointd/supervisor", "jointd.SupervisorEvent", supervisor_schema().dump()},
      {"/jointd/transforms", "foxglove.FrameTransforms", frame_transforms_schema().dump()},
      {"/robot_description", "std_msgs/String", robot_description_schema().dump()},
  };
  return list;
}

std::vector<ChannelDescriptor> channels_for(bool robot_model) {
  const std::vector<ChannelDescriptor>& all = channels();
  return {all.begin(), robot_model ? all.end() : all.begin() + kTransforms};
}

std::string joints_message(const core::TelemetryRow& row, std::span<const std::string> names,
                           std::span<const hal::FootInfo> feet) {
  Json joints = Json::array();
  for (std::size_t j = 0; j < row.joint_count && j < names.size(); ++j) {
    Json joint{{"name", names[j]}};
    const auto values = core::joint_sample_values(row.joints[j]);
    for (std::size_t v = 0; v < values.size(); ++v) joint[core::kJointSampleNames[v]] = values[v];
    joints.push_back(std::move(joint));
  }
  Json foot_list = Json::array();
  for (std::size_t f = 0; f < row.foot_count && f < feet.size(); ++f) {
    const hal::FootState& foot = row.feet[f];
    foot_list.push_back(Json{
        {"name", feet[f].name},
        {"valid", foot.valid},
        {"forces_n",
         std::vector<double>(foot.force.begin(),
                             foot.force.begin() + static_cast<std::ptrdiff_t>(feet[f].cells))}});
  }
  return Json{{"time_s", row.time},
              {"tick", row.tick},
              {"phase", row.phase},
              {"joints", joints},
              {"feet", foot_list}}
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
  return Json{{"timestamp", timestamp(line.unix_ns)},
              {"level", static_cast<int>(line.level)},
              {"message", line.message},
              {"name", line.name},
              {"file", line.file},
              {"line", line.line}}
      .dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::string supervisor_message(const core::SupervisorEvent& event,
                               std::span<const std::string> names) {
  Json message{{"time_s", event.time},
               {"tick", event.tick},
               {"cycle", event.cycle},
               {"joint", event.joint < names.size() ? names[event.joint] : std::string()},
               {"kind", core::kind_name(event.kind)},
               {"count", event.count}};
  if (core::is_delay_event(event.kind)) {
    message["delay_ticks"] = static_cast<std::uint32_t>(event.value);
    message["confidence"] = event.reference;
  } else if (core::is_balance_event(event.kind)) {  // a margin, not an angle
    message["value_mm"] = event.value * 1e3;
    message["reference_mm"] = event.reference * 1e3;
  } else {
    message["value_deg"] = settings::degrees(event.value);
    message["reference_deg"] = settings::degrees(event.reference);
  }
  return message.dump();
}

std::string health_message(const nlohmann::json& stats) {
  Json health = Json::object();
  for (const char* key : {"time_s", "drives", "ticks", "overruns", "missed_periods",
                          "telemetry_dropped", "invalid_joint_samples", "non_finite_faults",
                          "backend", "stage_timing", "boards", "delay_estimates"}) {
    if (stats.contains(key)) health[key] = stats[key];
  }
  return health.dump();
}

std::string transforms_message(std::span<const kinematics::FrameTransform> transforms,
                               std::uint64_t unix_ns) {
  const Json stamp = timestamp(static_cast<std::int64_t>(unix_ns));
  Json list = Json::array();
  for (const kinematics::FrameTransform& t : transforms) {
    list.push_back(Json{
        {"timestamp", stamp},
        {"parent_frame_id", t.parent_frame_id},
        {"child_frame_id", t.child_frame_id},
        {"translation", {{"x", t.translation.x}, {"y", t.translation.y}, {"z", t.translation.z}}},
        {"rotation",
         {{"x", t.rotation.x}, {"y", t.rotation.y}, {"z", t.rotation.z}, {"w", t.rotation.w}}}});
  }
  return Json{{"transforms", std::move(list)}}.dump();
}

std::string robot_description_message(const std::string& urdf) {
  return Json{{"data", urdf}}.dump(-1, ' ', false, Json::error_handler_t::replace);
}

RobotPoses::RobotPoses(kinematics::RobotModel model, std::span<const std::string> joint_names)
    : model_(std::move(model)),
      order_(model_.order(joint_names)),
      positions_(order_.size(), 0.0),
      transforms_(model_.frame_transforms()) {
  for (std::size_t i = 1; i < transforms_.size(); ++i) {  // [0] is world -> base
    const double z = model_.pose_in_base(transforms_[i].child_frame_id, {}).translation.z;
    standing_height_ = std::max(standing_height_, -z);
  }
}

std::string RobotPoses::message(const core::TelemetryRow& row, std::uint64_t unix_ns) {
  for (std::size_t j = 0; j < positions_.size() && j < row.joint_count; ++j) {
    positions_[j] = row.joints[j].measured;
  }
  kinematics::BasePose base;
  base.position.z = standing_height_;
  if (row.base.valid) {
    base.roll = row.base.roll;
    base.pitch = row.base.pitch;
  }
  if (row.base.valid && row.base.placed) {
    base.position = {row.base.x, row.base.y, row.base.height};
    base.yaw = row.base.yaw;
  }
  model_.update(order_, positions_, base, transforms_);
  return transforms_message(transforms_, unix_ns);
}

}  // namespace jointd::live
