#include "live/channels.hpp"

#include <jointd/settings/fields.hpp>

#include <algorithm>
#include <type_traits>

#include "control/field_json.hpp"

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

// A struct's declared fields (settings/fields.hpp) as a schema's properties, under their keys.
template <class Struct>
Json fields_schema() {
  Json properties = Json::object();
  settings::for_each_field<Struct>([&](const auto& field) {
    properties[std::string(field.key)] =
        std::is_floating_point_v<typename std::decay_t<decltype(field)>::value_type> ? number()
                                                                                     : integer();
  });
  return object(std::move(properties));
}

Json cycles_schema() {
  Json gait = fields_schema<core::CycleGait>();
  gait["properties"]["steps_total"] = integer();
  gait["properties"]["distance_total_m"] = number();
  gait["description"] =
      "a gait's cycle (a stride): the steps its plan began and the pelvis's travel in it, the "
      "run's totals so far, and the measured ZMP's RMS error from the planned in single support";
  Json balance = fields_schema<core::CycleBalance>();
  balance["description"] = "the cycle's balance from the feet's load cells (docs/balance.md)";
  return object({{"cycle", integer()},
                 {"end_time_s", number()},
                 {"max_tilt_deg", number()},
                 {"min_height_m", number()},
                 {"joints", array_of(object({{"name", string()},
                                             {"rms_deg", number()},
                                             {"max_deg", number()},
                                             {"learning_frozen", Json{{"type", "boolean"}}}}))},
                 {"balance", std::move(balance)},
                 {"gait", std::move(gait)}});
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
  Json schema = fields_schema<core::StageSummary>();
  schema["properties"]["name"] = string();
  return schema;
}

Json stage_timing_schema() {
  Json controller = stage_figures_schema();
  controller["properties"]["rate"] = string();
  controller["properties"]["instances"] = integer();
  Json instance = fields_schema<core::StageSummary>();
  instance["properties"]["joint"] = string();
  instance["description"] =
      "one instance of the plugin, on its joint: each update a sample (no budget of its own)";
  controller["properties"]["joints"] = array_of(std::move(instance));
  Json schema = object({{"enabled", Json{{"type", "boolean"}}},
                        {"stages", array_of(stage_figures_schema())},
                        {"controllers", array_of(std::move(controller))}});
  schema["description"] =
      "where the loop's ticks spend their time since the start: each stage of the tick (read, "
      "balance, trajectory, motion, supervisor, velocity, write, advance, tick) and each "
      "controller plugin (all its instances in one tick) and each of its instances (per joint), in "
      "us, and the times each took longer "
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

// One of Foxglove's well-known schemas: its properties, all of them required.
Json foxglove_object(const char* title, Json properties) {
  Json schema = object(std::move(properties));
  schema["title"] = title;
  schema["required"] = Json::array();
  for (const auto& [key, value] : schema["properties"].items()) schema["required"].push_back(key);
  return schema;
}

Json xyz(const char* title) {
  return foxglove_object(title, {{"x", number()}, {"y", number()}, {"z", number()}});
}
Json quaternion_schema() {
  return foxglove_object("foxglove.Quaternion",
                         {{"x", number()}, {"y", number()}, {"z", number()}, {"w", number()}});
}

// Foxglove's well-known foxglove.FrameTransforms (its JSON Schema, trimmed of descriptions).
Json frame_transforms_schema() {
  Json transform = object({{"timestamp", time_schema()},
                           {"parent_frame_id", string()},
                           {"child_frame_id", string()},
                           {"translation", xyz("foxglove.Vector3")},
                           {"rotation", quaternion_schema()}});
  transform["title"] = "foxglove.FrameTransform";
  transform["required"] = {"timestamp", "parent_frame_id", "child_frame_id", "translation",
                           "rotation"};
  Json schema = object({{"transforms", array_of(std::move(transform))}});
  schema["title"] = "foxglove.FrameTransforms";
  schema["required"] = {"transforms"};
  return schema;
}

// Foxglove's well-known foxglove.SceneUpdate (its JSON Schema, trimmed of descriptions), with the
// primitives the balance scene draws (lines, triangles, spheres) in full and the others it sends
// empty as bare arrays.
Json scene_update_schema() {
  const Json boolean{{"type", "boolean"}};
  const Json pose = foxglove_object("foxglove.Pose", {{"position", xyz("foxglove.Vector3")},
                                                      {"orientation", quaternion_schema()}});
  const Json color = foxglove_object(
      "foxglove.Color", {{"r", number()}, {"g", number()}, {"b", number()}, {"a", number()}});
  const Json points = array_of(xyz("foxglove.Point3"));
  const Json indices = array_of(Json{{"type", "integer"}, {"minimum", 0}});
  const auto enumeration = [](const char* title, std::initializer_list<const char*> names) {
    Json choices = Json::array();
    int value = 0;
    for (const char* name : names) choices.push_back(Json{{"title", name}, {"const", value++}});
    return Json{{"title", title}, {"oneOf", std::move(choices)}};
  };
  const Json line = foxglove_object(
      "foxglove.LinePrimitive",
      {{"type", enumeration("foxglove.LineType", {"LINE_STRIP", "LINE_LOOP", "LINE_LIST"})},
       {"pose", pose},
       {"thickness", number()},
       {"scale_invariant", boolean},
       {"points", points},
       {"color", color},
       {"colors", array_of(color)},
       {"indices", indices}});
  const Json triangles =
      foxglove_object("foxglove.TriangleListPrimitive", {{"pose", pose},
                                                         {"points", points},
                                                         {"color", color},
                                                         {"colors", array_of(color)},
                                                         {"indices", indices}});
  const Json sphere =
      foxglove_object("foxglove.SpherePrimitive",
                      {{"pose", pose}, {"size", xyz("foxglove.Vector3")}, {"color", color}});
  Json duration = time_schema();
  duration["title"] = "duration";
  duration["properties"]["sec"].erase("minimum");
  const Json entity = foxglove_object(
      "foxglove.SceneEntity",
      {{"timestamp", time_schema()},
       {"frame_id", string()},
       {"id", string()},
       {"lifetime", std::move(duration)},
       {"frame_locked", boolean},
       {"metadata", array_of(foxglove_object("foxglove.KeyValuePair",
                                             {{"key", string()}, {"value", string()}}))},
       {"arrows", Json{{"type", "array"}}},
       {"cubes", Json{{"type", "array"}}},
       {"spheres", array_of(sphere)},
       {"cylinders", Json{{"type", "array"}}},
       {"lines", array_of(line)},
       {"triangles", array_of(triangles)},
       {"texts", Json{{"type", "array"}}},
       {"models", Json{{"type", "array"}}}});
  const Json deletion = foxglove_object(
      "foxglove.SceneEntityDeletion",
      {{"timestamp", time_schema()},
       {"type", enumeration("foxglove.SceneEntityDeletionType", {"MATCHING_ID", "ALL"})},
       {"id", string()}});
  return foxglove_object("foxglove.SceneUpdate",
                         {{"deletions", array_of(deletion)}, {"entities", array_of(entity)}});
}

Json robot_description_schema() {
  Json schema = object({{"data", string()}});
  schema["description"] = "the robot's URDF, for Foxglove's 3D panel";
  return schema;
}

}  // namespace

Json timestamp(std::int64_t unix_ns) {
  constexpr std::int64_t kNanosPerSecond = 1'000'000'000;
  return Json{{"sec", unix_ns / kNanosPerSecond}, {"nsec", unix_ns % kNanosPerSecond}};
}

const std::vector<ChannelDescriptor>& channels() {
  static const std::vector<ChannelDescriptor> list{
      {"/jointd/joints", "jointd.Joints", joints_schema().dump()},
      {"/jointd/cycles", "jointd.Cycle", cycles_schema().dump()},
      {"/jointd/log", "foxglove.Log", log_schema().dump()},
      {"/jointd/health", "jointd.Health", health_schema().dump()},
      {"/jointd/supervisor", "jointd.SupervisorEvent", supervisor_schema().dump()},
      {"/jointd/transforms", "foxglove.FrameTransforms", frame_transforms_schema().dump()},
      {"/robot_description", "std_msgs/String", robot_description_schema().dump()},
      {"/jointd/balance", "foxglove.SceneUpdate", scene_update_schema().dump()},
  };
  return list;
}

std::vector<ChannelDescriptor> channels_for(bool robot_model, bool feet) {
  const std::vector<ChannelDescriptor>& all = channels();
  const Channel end = !robot_model ? kTransforms : !feet ? kBalance : kChannelCount;
  return {all.begin(), all.begin() + end};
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

std::string cycle_message(const core::CycleRecord& record, std::span<const std::string> names,
                          const core::CycleGait& walked) {
  Json joints = Json::array();
  for (std::size_t j = 0; j < record.joint_count && j < names.size(); ++j) {
    joints.push_back(Json{{"name", names[j]},
                          {"rms_deg", settings::degrees(record.rms[j])},
                          {"max_deg", settings::degrees(record.max_abs[j])},
                          {"learning_frozen", ((record.learning_frozen >> j) & 1U) != 0}});
  }
  Json message{{"cycle", record.cycle},
               {"end_time_s", record.end_time},
               {"max_tilt_deg", settings::degrees(record.max_tilt)},
               {"min_height_m", record.min_height},
               {"joints", joints}};
  if (record.balance.measured_s > 0) message["balance"] = control::fields_json(record.balance);
  if (record.gait.steps > 0) {  // a walk's cycle, as the control socket's notification has it
    Json& gait = message["gait"] = control::fields_json(record.gait);
    gait["steps_total"] = walked.steps;
    gait["distance_total_m"] = walked.distance;
  }
  return message.dump();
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

kinematics::BasePose RobotPoses::base(const core::TelemetryRow& row) const noexcept {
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
  return base;
}

std::string RobotPoses::message(const core::TelemetryRow& row, std::uint64_t unix_ns) {
  for (std::size_t j = 0; j < positions_.size() && j < row.joint_count; ++j) {
    positions_[j] = row.joints[j].measured;
  }
  model_.update(order_, positions_, base(row), transforms_);
  return transforms_message(transforms_, unix_ns);
}

}  // namespace jointd::live
