#include "kinematics/robot_model.hpp"

#include <fmt/format.h>
#include <urdf_model/model.h>
#include <urdf_parser/urdf_parser.h>
#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainiksolverpos_lma.hpp>
#include <kdl/frames.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/segment.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>

#include <array>
#include <cmath>
#include <fstream>
#include <limits>
#include <sstream>
#include <utility>

namespace jointd::kinematics {
namespace {

KDL::Vector to_kdl(const urdf::Vector3& v) {
  return {v.x, v.y, v.z};
}

KDL::Frame to_kdl(const urdf::Pose& pose) {
  const auto& r = pose.rotation;
  return {KDL::Rotation::Quaternion(r.x, r.y, r.z, r.w), to_kdl(pose.position)};
}

// urdfdom's joint as KDL's, the way ROS's kdl_parser maps it: the joint sits at the child link's
// origin, its axis expressed in the parent link's frame.
KDL::Joint to_kdl(const urdf::Joint& joint, const std::string& source) {
  const KDL::Frame origin = to_kdl(joint.parent_to_joint_origin_transform);
  const KDL::Vector axis = origin.M * to_kdl(joint.axis);
  switch (joint.type) {
    case urdf::Joint::FIXED:
      return KDL::Joint(joint.name, KDL::Joint::Fixed);
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS:
      return KDL::Joint(joint.name, origin.p, axis, KDL::Joint::RotAxis);
    case urdf::Joint::PRISMATIC:
      return KDL::Joint(joint.name, origin.p, axis, KDL::Joint::TransAxis);
    default:
      throw ModelError(fmt::format(
          "{}: joint '{}' is floating or planar below the base; only the base's joint may be "
          "floating, every other joint must be revolute, continuous, prismatic or fixed",
          source, joint.name));
  }
}

void fill(FrameTransform& out, const KDL::Frame& frame) {
  out.translation = {frame.p.x(), frame.p.y(), frame.p.z()};
  frame.M.GetQuaternion(out.rotation.x, out.rotation.y, out.rotation.z, out.rotation.w);
}

}  // namespace

struct RobotModel::Kdl {
  struct Link {
    std::string parent;
    KDL::Segment segment;
    int joint = -1;         // model index of its movable joint, -1 for a fixed one
    int parent_index = -1;  // into links, -1 for the base
    double mass = 0;
    KDL::Vector centre;  // of mass, in the link's frame
  };
  KDL::Tree tree;
  std::vector<Link> links;  // depth-first below the base
  double base_mass = 0;
  KDL::Vector base_centre;
  std::map<std::string, std::vector<Vector3>> soles;  // per link with collision spheres
};

namespace {

void add_inertial(const urdf::Link& link, double& mass, KDL::Vector& centre) {
  if (!link.inertial) return;
  mass = link.inertial->mass;
  centre = to_kdl(link.inertial->origin.position);
}

std::vector<Vector3> sole_of(const urdf::Link& link) {
  std::vector<Vector3> points;
  for (const urdf::CollisionSharedPtr& collision : link.collision_array) {
    if (!collision || !collision->geometry || collision->geometry->type != urdf::Geometry::SPHERE)
      continue;
    const double radius = static_cast<const urdf::Sphere&>(*collision->geometry).radius;
    const urdf::Vector3& c = collision->origin.position;
    points.push_back({c.x, c.y, c.z - radius});
  }
  return points;
}

}  // namespace

RobotModel RobotModel::from_file(const std::filesystem::path& path) {
  std::ifstream file(path);
  if (!file) throw ModelError(fmt::format("{}: cannot open the URDF", path.string()));
  std::ostringstream text;
  text << file.rdbuf();
  if (!file) throw ModelError(fmt::format("{}: cannot read the URDF", path.string()));
  return from_text(std::move(text).str(), path.string());
}

RobotModel RobotModel::from_text(std::string urdf, const std::string& source) {
  return RobotModel(std::move(urdf), source);
}

RobotModel::RobotModel(std::string urdf, const std::string& source)
    : urdf_(std::move(urdf)), kdl_(std::make_unique<Kdl>()) {
  const urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(urdf_);
  if (!model) throw ModelError(fmt::format("{}: not a URDF that urdfdom can parse", source));
  urdf::LinkConstSharedPtr base = model->getRoot();
  world_frame_ = "world";
  if (base->child_joints.size() == 1 && base->child_joints[0]->type == urdf::Joint::FLOATING) {
    world_frame_ = base->name;
    base = base->child_links[0];
  }
  base_frame_ = base->name;
  kdl_->tree = KDL::Tree(base_frame_);
  add_inertial(*base, kdl_->base_mass, kdl_->base_centre);

  std::vector<urdf::LinkConstSharedPtr> pending(base->child_links.rbegin(),
                                                base->child_links.rend());
  while (!pending.empty()) {
    const urdf::LinkConstSharedPtr link = pending.back();
    pending.pop_back();
    const urdf::Joint& joint = *link->parent_joint;
    const KDL::Segment segment(link->name, to_kdl(joint, source),
                               to_kdl(joint.parent_to_joint_origin_transform));
    if (!kdl_->tree.addSegment(segment, joint.parent_link_name))
      throw ModelError(fmt::format("{}: link '{}' cannot join the tree at '{}'", source, link->name,
                                   joint.parent_link_name));
    int index = -1;
    if (segment.getJoint().getType() != KDL::Joint::Fixed) {
      index = static_cast<int>(kdl_->tree.getSegment(link->name)->second.q_nr);
      if (joint_names_.size() <= static_cast<std::size_t>(index)) joint_names_.resize(index + 1);
      joint_names_[index] = joint.name;
    }
    Kdl::Link entry{joint.parent_link_name, segment, index, -1, 0.0, KDL::Vector::Zero()};
    for (std::size_t i = 0; i < kdl_->links.size(); ++i)
      if (kdl_->links[i].segment.getName() == entry.parent)
        entry.parent_index = static_cast<int>(i);
    add_inertial(*link, entry.mass, entry.centre);
    if (std::vector<Vector3> sole = sole_of(*link); !sole.empty()) kdl_->soles[link->name] = sole;
    kdl_->links.push_back(std::move(entry));
    pending.insert(pending.end(), link->child_links.rbegin(), link->child_links.rend());
  }
}

RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;
RobotModel::~RobotModel() = default;

JointOrder RobotModel::order(std::span<const std::string> names) const {
  JointOrder order;
  order.model_to_outside_.assign(joint_names_.size(), -1);
  for (std::size_t outside = 0; outside < names.size(); ++outside) {
    int found = -1;
    for (std::size_t model = 0; model < joint_names_.size(); ++model)
      if (joint_names_[model] == names[outside]) found = static_cast<int>(model);
    if (found < 0) {
      order.unmatched_.push_back(names[outside]);
    } else {
      order.model_to_outside_[found] = static_cast<int>(outside);
    }
  }
  for (std::size_t model = 0; model < joint_names_.size(); ++model)
    if (order.model_to_outside_[model] < 0) order.unreached_.push_back(joint_names_[model]);
  order.size_ = names.size();
  return order;
}

std::vector<FrameTransform> RobotModel::frame_transforms() const {
  std::vector<FrameTransform> out;
  out.reserve(kdl_->links.size() + 1);
  out.push_back({world_frame_, base_frame_, {}, {}});
  for (const Kdl::Link& link : kdl_->links)
    out.push_back({link.parent, link.segment.getName(), {}, {}});
  return out;
}

void RobotModel::update(const JointOrder& order, std::span<const double> positions,
                        const BasePose& base, std::span<FrameTransform> out) const {
  fill(out[0], KDL::Frame(KDL::Rotation::RPY(base.roll, base.pitch, base.yaw),
                          {base.position.x, base.position.y, base.position.z}));
  for (std::size_t i = 0; i < kdl_->links.size(); ++i) {
    const Kdl::Link& link = kdl_->links[i];
    const int outside = link.joint < 0 ? -1 : order.model_to_outside_[link.joint];
    fill(out[i + 1], link.segment.pose(outside < 0 ? 0.0 : positions[outside]));
  }
}

std::vector<double> RobotModel::model_angles(const std::map<std::string, double>& positions) const {
  std::vector<double> angles(joint_names_.size(), 0.0);
  for (const auto& [name, angle] : positions) {
    std::size_t model = 0;
    while (model < joint_names_.size() && joint_names_[model] != name) ++model;
    if (model == joint_names_.size())
      throw std::invalid_argument(fmt::format("the model has no joint '{}'", name));
    angles[model] = angle;
  }
  return angles;
}

std::vector<FrameTransform> RobotModel::transforms(const std::map<std::string, double>& positions,
                                                   const BasePose& base) const {
  const std::vector<double> angles = model_angles(positions);
  const JointOrder identity = order(joint_names_);
  std::vector<FrameTransform> out = frame_transforms();
  update(identity, angles, base, out);
  return out;
}

FrameTransform RobotModel::pose_in_base(const std::string& link,
                                        const std::map<std::string, double>& positions) const {
  const std::vector<double> angles = model_angles(positions);
  KDL::JntArray q(static_cast<unsigned>(angles.size()));
  for (std::size_t i = 0; i < angles.size(); ++i) q(static_cast<unsigned>(i)) = angles[i];
  KDL::Frame frame;
  KDL::TreeFkSolverPos_recursive solver(kdl_->tree);
  if (solver.JntToCart(q, frame, link) < 0)
    throw std::invalid_argument(fmt::format("the model has no link '{}'", link));
  FrameTransform out{base_frame_, link, {}, {}};
  fill(out, frame);
  return out;
}

namespace {

// Each foot's chain of segments from the base, with the outside index of each segment's joint.
class KdlFootChains final : public balance::FootKinematics {
 public:
  struct Link {
    KDL::Segment segment;
    int outside = -1;  // index into foot_poses()' angles, -1 for a fixed or unreached joint
  };
  // The whole tree's links with their masses, parents before children, for the centre of mass.
  struct MassLink {
    KDL::Segment segment;
    int outside = -1;       // as Link's
    int parent_index = -1;  // into the mass links, -1 for the base
    double mass = 0;
    KDL::Vector centre;  // of mass, in the link's frame
  };
  KdlFootChains(std::vector<std::vector<Link>> chains, std::vector<MassLink> masses,
                double base_mass, const KDL::Vector& base_centre)
      : chains_(std::move(chains)),
        masses_(std::move(masses)),
        frames_(masses_.size()),
        base_mass_(base_mass),
        base_centre_(base_centre) {
    total_mass_ = base_mass_;
    for (const MassLink& link : masses_) total_mass_ += link.mass;
  }

  std::size_t feet() const noexcept override { return chains_.size(); }

  void foot_poses(std::span<const double> angles,
                  std::span<balance::Pose> out) const noexcept override {
    for (std::size_t f = 0; f < chains_.size() && f < out.size(); ++f) {
      KDL::Frame frame = KDL::Frame::Identity();
      for (const Link& link : chains_[f]) {
        const bool moved =
            link.outside >= 0 && static_cast<std::size_t>(link.outside) < angles.size();
        frame = frame * link.segment.pose(moved ? angles[link.outside] : 0.0);
      }
      for (int i = 0; i < 3; ++i) {
        for (int k = 0; k < 3; ++k) out[f].rotation[3 * i + k] = frame.M(i, k);
        out[f].translation[i] = frame.p(i);
      }
    }
  }

  bool centre_of_mass(std::span<const double> angles,
                      std::array<double, 3>& out) const noexcept override {
    if (total_mass_ <= 0) return false;
    KDL::Vector sum = base_mass_ * base_centre_;
    for (std::size_t i = 0; i < masses_.size(); ++i) {
      const MassLink& link = masses_[i];
      const bool moved =
          link.outside >= 0 && static_cast<std::size_t>(link.outside) < angles.size();
      const KDL::Frame parent =
          link.parent_index < 0 ? KDL::Frame::Identity() : frames_[link.parent_index];
      frames_[i] = parent * link.segment.pose(moved ? angles[link.outside] : 0.0);
      sum += link.mass * (frames_[i] * link.centre);
    }
    out = {sum.x() / total_mass_, sum.y() / total_mass_, sum.z() / total_mass_};
    return true;
  }

 private:
  std::vector<std::vector<Link>> chains_;
  std::vector<MassLink> masses_;
  mutable std::vector<KDL::Frame> frames_;  // per mass link, sized once: no allocation per call
  double base_mass_;
  KDL::Vector base_centre_;
  double total_mass_ = 0;
};

// Every link below the base (the model's, `Links`) with its mass, its joint's angle at the outside
// index `model_to_outside` gives it.
template <class Links>
std::vector<KdlFootChains::MassLink> mass_links(const Links& links,
                                                const std::vector<int>& model_to_outside) {
  std::vector<KdlFootChains::MassLink> out;
  for (const auto& link : links) {
    const int outside = link.joint < 0 ? -1 : model_to_outside[link.joint];
    out.push_back({link.segment, outside, link.parent_index, link.mass, link.centre});
  }
  return out;
}

}  // namespace

std::unique_ptr<balance::FootKinematics> RobotModel::foot_kinematics(
    std::span<const std::string> links, const JointOrder& order) const {
  std::vector<std::vector<KdlFootChains::Link>> chains;
  for (const std::string& link : links) {
    KDL::Chain chain;
    if (!kdl_->tree.getChain(base_frame_, link, chain))
      throw ModelError(fmt::format("the model has no link '{}' below '{}'", link, base_frame_));
    std::vector<KdlFootChains::Link> foot;
    for (const KDL::Segment& segment : chain.segments) {
      int outside = -1;
      if (segment.getJoint().getType() != KDL::Joint::Fixed) {
        const auto model = kdl_->tree.getSegment(segment.getName())->second.q_nr;
        outside = order.model_to_outside_[model];
      }
      foot.push_back({segment, outside});
    }
    chains.push_back(std::move(foot));
  }
  return std::make_unique<KdlFootChains>(std::move(chains),
                                         mass_links(kdl_->links, order.model_to_outside_),
                                         kdl_->base_mass, kdl_->base_centre);
}

namespace {

class KdlLegSolver final : public LegSolver {
 public:
  KdlLegSolver(KDL::Chain chain, std::vector<std::size_t> joints)
      : chain_(std::move(chain)),
        joints_(std::move(joints)),
        solver_(chain_, 1e-9, 200),
        forward_(chain_),
        seed_(chain_.getNrOfJoints()),
        result_(chain_.getNrOfJoints()) {}

  double solve(const Vector3& foot, std::span<double> angles) const override {
    for (std::size_t i = 0; i < joints_.size(); ++i) seed_(i) = angles[joints_[i]];
    const KDL::Frame target(KDL::Rotation::Identity(), {foot.x, foot.y, foot.z});
    // Whatever the solver's code (its iterations or its steps ran out), the pose error left says
    // whether the foot got there.
    solver_.CartToJnt(seed_, target, result_);
    KDL::Frame reached;
    forward_.JntToCart(result_, reached);
    for (std::size_t i = 0; i < joints_.size(); ++i) angles[joints_[i]] = result_(i);
    const KDL::Twist error = KDL::diff(reached, target);
    const double left = std::max(error.vel.Norm(), error.rot.Norm());
    return std::isfinite(left) ? left : std::numeric_limits<double>::infinity();
  }
  const std::vector<std::size_t>& joints() const noexcept override { return joints_; }

 private:
  KDL::Chain chain_;
  std::vector<std::size_t> joints_;
  mutable KDL::ChainIkSolverPos_LMA solver_;
  mutable KDL::ChainFkSolverPos_recursive forward_;
  mutable KDL::JntArray seed_, result_;
};

}  // namespace

std::unique_ptr<LegSolver> RobotModel::leg_solver(const std::string& foot,
                                                  const JointOrder& order) const {
  KDL::Chain chain;
  if (!kdl_->tree.getChain(base_frame_, foot, chain))
    throw ModelError(fmt::format("the model has no link '{}' below '{}'", foot, base_frame_));
  std::vector<std::size_t> joints;
  for (const KDL::Segment& segment : chain.segments) {
    if (segment.getJoint().getType() == KDL::Joint::Fixed) continue;
    const int outside =
        order.model_to_outside_[kdl_->tree.getSegment(segment.getName())->second.q_nr];
    if (outside < 0)
      throw ModelError(fmt::format("joint '{}' of the chain to '{}' is not one of the robot's",
                                   segment.getJoint().getName(), foot));
    joints.push_back(static_cast<std::size_t>(outside));
  }
  return std::make_unique<KdlLegSolver>(std::move(chain), std::move(joints));
}

Vector3 RobotModel::centre_of_mass(const JointOrder& order,
                                   std::span<const double> positions) const {
  const KdlFootChains body({}, mass_links(kdl_->links, order.model_to_outside_), kdl_->base_mass,
                           kdl_->base_centre);
  std::array<double, 3> com{};
  body.centre_of_mass(positions, com);
  return {com[0], com[1], com[2]};
}

double RobotModel::mass() const noexcept {
  double total = kdl_->base_mass;
  for (const Kdl::Link& link : kdl_->links) total += link.mass;
  return total;
}

std::vector<Vector3> RobotModel::sole_points(const std::string& link) const {
  const auto found = kdl_->soles.find(link);
  if (found == kdl_->soles.end())
    throw ModelError(fmt::format("the model's link '{}' has no collision spheres", link));
  return found->second;
}

}  // namespace jointd::kinematics
