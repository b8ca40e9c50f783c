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
#include "kinematics/robot_model.hpp"

namespace jointd::live {

// Indices into channels(); a channel's id on the wire is its index. The robot's channels come
// last, its feet's last of all, so the list without a URDF or without feet (channels_for()) is a
// prefix of the whole one.
enum Channel : std::uint32_t {
  kJoints,
  kCycles,
  kLog,
  kHealth,
  kSupervisor,        // the learning supervisor's decisions
  kTransforms,        // foxglove.FrameTransforms, the links' poses (needs a URDF)
  kRobotDescription,  // {"data": URDF text}, what Foxglove's 3D panel draws (needs a URDF)
  kBalance,           // foxglove.SceneUpdate: feet, ZMPs, support polygon (a URDF and feet)
  kChannelCount
};

struct ChannelDescriptor {
  std::string topic;
  std::string schema_name;
  std::string schema;  // JSON Schema text
};

const std::vector<ChannelDescriptor>& channels();
// The channels to advertise: every one with a robot model and feet, without feet all but
// kBalance, without a robot model those before kTransforms.
std::vector<ChannelDescriptor> channels_for(bool robot_model, bool feet);

// Foxglove's time (`{sec, nsec}`) of a time in nanoseconds.
nlohmann::json timestamp(std::int64_t unix_ns);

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

// /jointd/joints: one telemetry row, each joint by name, and each foot's load cells where the
// backend has them (`feet`: Backend::feet(), the row's order).
std::string joints_message(const core::TelemetryRow& row, std::span<const std::string> names,
                           std::span<const hal::FootInfo> feet);
// /jointd/cycles: one finished cycle's RMS and largest error per joint, its balance where the
// feet are measured and, a gait's, its walk with `walked` (core::WalkTotals::total(), this cycle
// included).
std::string cycle_message(const core::CycleRecord& record, std::span<const std::string> names,
                          const core::CycleGait& walked);
// /jointd/log: foxglove.Log.
std::string log_message(const LogLine& line);
// /jointd/supervisor: one decision of the learning supervisor; `names` by joint index.
std::string supervisor_message(const core::SupervisorEvent& event,
                               std::span<const std::string> names);
// /jointd/health: the drives, the loop's and clock's counters and the boards, picked from the
// control socket's `stats` answer.
std::string health_message(const nlohmann::json& stats);
// /jointd/transforms: foxglove.FrameTransforms, each transform stamped `unix_ns`.
std::string transforms_message(std::span<const kinematics::FrameTransform> transforms,
                               std::uint64_t unix_ns);
// /robot_description: the URDF text as {"data": ...}, the string message Foxglove's 3D panel
// reads from a topic of that name.
std::string robot_description_message(const std::string& urdf);

// The measured joint angles of telemetry rows through the robot model, into transforms messages:
// the buffers are made once, so a row costs only its JSON.
class RobotPoses {
 public:
  // `joint_names` in the telemetry rows' order; names the model lacks are left out (listed in
  // order().unmatched()).
  RobotPoses(kinematics::RobotModel model, std::span<const std::string> joint_names);

  const kinematics::RobotModel& model() const noexcept { return model_; }
  const kinematics::JointOrder& order() const noexcept { return order_; }
  // The base's height when it is not measured: standing straight, the lowest link frame (GuRoo's
  // ankles) on the floor.
  double standing_height() const noexcept { return standing_height_; }
  // The row's base: where the backend placed it (the simulator) the pelvis at its x, y, height
  // and roll, pitch, yaw; with only the attitude known (an IMU) roll and pitch at
  // standing_height(); unmeasured level at standing_height().
  kinematics::BasePose base(const core::TelemetryRow& row) const noexcept;
  // The row's measured angles at its base(). Stamped `unix_ns`.
  std::string message(const core::TelemetryRow& row, std::uint64_t unix_ns);

 private:
  kinematics::RobotModel model_;
  kinematics::JointOrder order_;
  std::vector<double> positions_;
  std::vector<kinematics::FrameTransform> transforms_;
  double standing_height_ = 0;
};

}  // namespace jointd::live
