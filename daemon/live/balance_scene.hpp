// /jointd/balance: the balance of a telemetry row drawn for Foxglove's 3D panel as a
// foxglove.SceneUpdate in the `world` frame: each foot's sole (the outline of its load cells) where
// the measured joint angles and the base put it, the support polygon and the measured ZMP (the
// centre of pressure) from the loop's balance estimate, and a walking gait's planned ZMP. Built
// once off the RT path; a row then costs its JSON (the main thread's, never the RT thread's).
#pragma once

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "balance/foot_kinematics.hpp"
#include "balance/support_polygon.hpp"
#include "core/control_loop.hpp"
#include "live/channels.hpp"

namespace jointd::live {

class BalanceScene {
 public:
  // The feet (Backend::feet(), the rows' order) on `poses`' model; a foot carrying less than
  // `min_load_n` (the balance estimate's balance.min_foot_load_n) is drawn unloaded. Throws
  // kinematics::ModelError for a foot link the model lacks.
  BalanceScene(const RobotPoses& poses, std::span<const hal::FootInfo> feet, double min_load_n);

  // The row's scene at `base` (RobotPoses::base()), stamped `unix_ns`: first a deletion of every
  // entity (what the row does not measure disappears), then the entities `feet` (a line loop per
  // sole, green while the foot carries `min_load_n`, grey when not), and with the balance measured
  // `support_polygon` (its outline and a translucent fill) and `measured_zmp` (a sphere), and
  // while a gait walks `planned_zmp` (a sphere; its support, the plan's step and the phase as
  // metadata).
  std::string message(const core::TelemetryRow& row, const kinematics::BasePose& base,
                      std::uint64_t unix_ns);

 private:
  std::vector<hal::FootInfo> feet_;
  std::unique_ptr<balance::FootKinematics> kinematics_;
  std::vector<std::vector<std::size_t>> outlines_;  // per foot, its cells around the sole
  std::vector<double> angles_;
  std::vector<balance::Pose> poses_;
  double min_load_n_;
};

}  // namespace jointd::live
