// The robot's link poses for a live view: the URDF's tree in orocos-kdl, evaluated for measured
// joint angles and a base pose into exactly what foxglove.FrameTransforms carries (one transform a
// link, parent link to child link, plus `world` to the base). Off the RT path: the model is built
// once from the file (allocating, throwing), update() then allocates nothing.
#pragma once

#include <cstddef>
#include <filesystem>
#include <map>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <vector>

#include "balance/foot_kinematics.hpp"

namespace jointd::kinematics {

// A URDF that cannot be read or that KDL cannot represent; the message names the file.
class ModelError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Vector3 {
  double x = 0, y = 0, z = 0;
};

struct Quaternion {
  double x = 0, y = 0, z = 0, w = 1;
};

// One foxglove.FrameTransform without its timestamp (the caller stamps the sample's time).
struct FrameTransform {
  std::string parent_frame_id;
  std::string child_frame_id;
  Vector3 translation;
  Quaternion rotation;
};

// The base link's pose in `world`: position in m, attitude as fixed-axis roll about x, then pitch
// about y, then yaw about z (rad), i.e. R = Rz(yaw) Ry(pitch) Rx(roll).
struct BasePose {
  Vector3 position;
  double roll = 0, pitch = 0, yaw = 0;
};

// How an outside joint list (the HAL's, in its order) lands on the model's joints. Names the model
// lacks are listed in unmatched() and their values dropped; model joints no name reaches stay at
// their zero angle (listed in unreached()).
class JointOrder {
 public:
  std::size_t size() const noexcept { return size_; }
  const std::vector<std::string>& unmatched() const noexcept { return unmatched_; }
  const std::vector<std::string>& unreached() const noexcept { return unreached_; }

 private:
  friend class RobotModel;
  std::size_t size_ = 0;
  std::vector<int> model_to_outside_;  // per model joint: its outside index, or -1
  std::vector<std::string> unmatched_;
  std::vector<std::string> unreached_;
};

// One leg's inverse kinematics over its chain from the base to its foot: orocos-kdl's
// Levenberg-Marquardt solver, bounded iterations. Off the RT path (the gait's plan when its motion
// is loaded).
class LegSolver {
 public:
  virtual ~LegSolver() = default;
  // Angles in the JointOrder's order: the chain's joints seeded from `angles`, solved into them for
  // the foot link at `foot` in the base frame with the base's orientation. Returns the pose error
  // left: the larger of the position's (m) and the orientation's (rad).
  virtual double solve(const Vector3& foot, std::span<double> angles) const = 0;
  // The chain's joints, as indices of the JointOrder.
  virtual const std::vector<std::size_t>& joints() const noexcept = 0;
};

class RobotModel {
 public:
  // Reads and parses the URDF; throws ModelError naming `path`.
  static RobotModel from_file(const std::filesystem::path& path);
  // Parses URDF text; `source` names it in errors.
  static RobotModel from_text(std::string urdf, const std::string& source);

  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(RobotModel&&) noexcept;
  ~RobotModel();

  // The URDF as read, for Foxglove's 3D panel (a `/robot_description` parameter or topic).
  const std::string& urdf() const noexcept { return urdf_; }
  // The fixed frame the base moves in: the URDF's root when it is joined to the base by a
  // floating joint (GuRoo's `world`), otherwise "world".
  const std::string& world_frame() const noexcept { return world_frame_; }
  // The base link, whose pose in world_frame() the caller gives (GuRoo's `pelvis`).
  const std::string& base_frame() const noexcept { return base_frame_; }
  // The movable joints, in the model's order (the order of update()'s model-ordered angles).
  const std::vector<std::string>& joint_names() const noexcept { return joint_names_; }

  JointOrder order(std::span<const std::string> names) const;

  // world -> base first, then one transform per link below the base (fixed joints included), in
  // depth-first order of the tree; identity rotations, zero angles. Reuse it with update().
  std::vector<FrameTransform> frame_transforms() const;

  // Writes translations and rotations into `out` (from frame_transforms()) for angles given in
  // `order`'s joint order. Allocates nothing; positions.size() must equal order.size().
  void update(const JointOrder& order, std::span<const double> positions, const BasePose& base,
              std::span<FrameTransform> out) const;
  // The same for angles by joint name (unlisted joints at zero); throws std::invalid_argument
  // for a name the model lacks.
  std::vector<FrameTransform> transforms(const std::map<std::string, double>& positions,
                                         const BasePose& base = {}) const;

  // A link's pose relative to the base link, by KDL's tree solver (angles by name, unlisted at
  // zero): for checks and tools, not the telemetry path.
  FrameTransform pose_in_base(const std::string& link,
                              const std::map<std::string, double>& positions) const;

  // The chains from the base to `links` (the feet), for the balance estimate: its foot_poses()
  // takes angles in `order`'s joint order and allocates nothing. Throws ModelError for a link the
  // model lacks.
  std::unique_ptr<balance::FootKinematics> foot_kinematics(std::span<const std::string> links,
                                                           const JointOrder& order) const;

  // The chain from the base to `foot` for inverse kinematics; throws ModelError for a link the
  // model lacks or a chain whose joints are not all in `order`.
  std::unique_ptr<LegSolver> leg_solver(const std::string& foot, const JointOrder& order) const;
  // The whole robot's centre of mass in the base frame for angles in `order`'s joint order, and
  // its mass (kg): the URDF's links' masses at their inertial origins.
  Vector3 centre_of_mass(const JointOrder& order, std::span<const double> positions) const;
  double mass() const noexcept;
  // The lowest points of a link's collision spheres (their centres less the radius along z), in
  // the link's frame: a foot's sole. Throws ModelError for a link the model lacks.
  std::vector<Vector3> sole_points(const std::string& link) const;

 private:
  struct Kdl;
  RobotModel(std::string urdf, const std::string& source);
  std::vector<double> model_angles(const std::map<std::string, double>& positions) const;

  std::string urdf_;
  std::string world_frame_;
  std::string base_frame_;
  std::vector<std::string> joint_names_;
  std::unique_ptr<Kdl> kdl_;
};

}  // namespace jointd::kinematics
