// The link poses of config/guroo.urdf through orocos-kdl, checked against the URDF's own numbers
// (read with urdfdom here, not through the model under test).
#include "kinematics/robot_model.hpp"

#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>
#include <yaml-cpp/yaml.h>

#include <jointd/hal/joint_map.hpp>

#include <array>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <random>
#include <set>
#include <sstream>

namespace jointd::kinematics {
namespace {

const std::filesystem::path kUrdf = std::filesystem::path(JOINTD_SOURCE_DIR) / "config/guroo.urdf";
const std::filesystem::path kHal =
    std::filesystem::path(JOINTD_SOURCE_DIR) / "config/hal/guroo.yaml";
constexpr double kTol = 1e-12;

std::string read(const std::filesystem::path& path) {
  std::ifstream file(path);
  std::ostringstream text;
  text << file.rdbuf();
  return text.str();
}

urdf::ModelInterfaceSharedPtr urdf_model() {
  return urdf::parseURDF(read(kUrdf));
}

std::vector<std::string> hal_joint_names() {
  const YAML::Node root = YAML::LoadFile(kHal.string());
  std::vector<std::string> names;
  for (const hal::JointInfo& joint : hal::parse_hal_config({root["hal"], kHal.string()}).joints)
    names.push_back(joint.name);
  return names;
}

// The origin of `joint` in its parent link, from the URDF.
urdf::Vector3 origin(const std::string& joint) {
  return urdf_model()->getJoint(joint)->parent_to_joint_origin_transform.position;
}

const FrameTransform& find(const std::vector<FrameTransform>& transforms,
                           const std::string& child) {
  for (const FrameTransform& t : transforms)
    if (t.child_frame_id == child) return t;
  throw std::runtime_error("no transform to " + child);
}

double norm(const Quaternion& q) {
  return std::sqrt(q.x * q.x + q.y * q.y + q.z * q.z + q.w * q.w);
}

TEST(RobotModel, GurooHasTheBaseOnAFloatingJointInWorld) {
  const RobotModel model = RobotModel::from_file(kUrdf);
  EXPECT_EQ(model.world_frame(), "world");
  EXPECT_EQ(model.base_frame(), "pelvis");
  EXPECT_EQ(model.urdf(), read(kUrdf));
  EXPECT_EQ(model.joint_names().size(), 21u);
}

TEST(RobotModel, EveryHalJointIsAModelJoint) {
  const RobotModel model = RobotModel::from_file(kUrdf);
  const std::vector<std::string> hal = hal_joint_names();
  ASSERT_EQ(hal.size(), 21u);
  const JointOrder order = model.order(hal);
  EXPECT_EQ(order.size(), 21u);
  EXPECT_TRUE(order.unmatched().empty());
  EXPECT_TRUE(order.unreached().empty());
}

TEST(RobotModel, OneTransformPerLinkFormingATreeFromWorld) {
  const RobotModel model = RobotModel::from_file(kUrdf);
  const std::vector<FrameTransform> transforms = model.frame_transforms();
  std::vector<urdf::LinkSharedPtr> links;
  urdf_model()->getLinks(links);
  ASSERT_EQ(transforms.size(), links.size() - 1);  // every link but world is someone's child
  EXPECT_EQ(transforms[0].parent_frame_id, "world");
  EXPECT_EQ(transforms[0].child_frame_id, "pelvis");
  std::set<std::string> known{"world"};
  for (const FrameTransform& t : transforms) {
    EXPECT_TRUE(known.contains(t.parent_frame_id)) << t.parent_frame_id << " before its parent";
    EXPECT_TRUE(known.insert(t.child_frame_id).second) << t.child_frame_id << " twice";
  }
}

TEST(RobotModel, ZeroPoseReproducesTheJointOrigins) {
  const RobotModel model = RobotModel::from_file(kUrdf);
  const std::vector<FrameTransform> transforms = model.transforms({});
  const urdf::ModelInterfaceSharedPtr urdf = urdf_model();
  for (std::size_t i = 1; i < transforms.size(); ++i) {
    const FrameTransform& t = transforms[i];
    const urdf::JointSharedPtr joint = urdf->getLink(t.child_frame_id)->parent_joint;
    EXPECT_EQ(t.parent_frame_id, joint->parent_link_name);
    const urdf::Pose& o = joint->parent_to_joint_origin_transform;
    EXPECT_NEAR(t.translation.x, o.position.x, kTol) << joint->name;
    EXPECT_NEAR(t.translation.y, o.position.y, kTol) << joint->name;
    EXPECT_NEAR(t.translation.z, o.position.z, kTol) << joint->name;
    // The same rotation as the origin's (q and -q are one rotation).
    const double dot = t.rotation.x * o.rotation.x + t.rotation.y * o.rotation.y +
                       t.rotation.z * o.rotation.z + t.rotation.w * o.rotation.w;
    EXPECT_NEAR(std::abs(dot), 1.0, kTol) << joint->name;
  }
}

// Pelvis to hip centre, thigh and shank lengths of the left leg, from the URDF.
struct LeftLeg {
  urdf::Vector3 hip = [] {
    const urdf::Vector3 yaw = origin("l_hip_yaw"), roll = origin("l_hip_roll");
    return urdf::Vector3(yaw.x + roll.x, yaw.y + roll.y, yaw.z + roll.z);
  }();
  double thigh = -origin("l_knee_pitch").z;
  double shank = -origin("l_ankle_pitch").z;
};

TEST(RobotModel, KneeBentNinetyDegreesPutsTheFootAShankBehindTheKnee) {
  const RobotModel model = RobotModel::from_file(kUrdf);
  const LeftLeg leg;
  ASSERT_NEAR(leg.thigh, 0.29, kTol);
  ASSERT_NEAR(leg.shank, 0.30, kTol);
  const FrameTransform straight = model.pose_in_base("l_foot", {});
  EXPECT_NEAR(straight.translation.x, leg.hip.x, kTol);
  EXPECT_NEAR(straight.translation.z, leg.hip.z - leg.thigh - leg.shank, kTol);

  // Knee + bends the knee (docs/guroo-model.md): the shank swings back, horizontal at 90°.
  const FrameTransform bent =
      model.pose_in_base("l_foot", {{"l_knee_pitch", std::numbers::pi / 2}});
  EXPECT_EQ(bent.parent_frame_id, "pelvis");
  EXPECT_NEAR(bent.translation.x, leg.hip.x - leg.shank, kTol);
  EXPECT_NEAR(bent.translation.y, leg.hip.y, kTol);
  EXPECT_NEAR(bent.translation.z, leg.hip.z - leg.thigh, kTol);
  // The foot turned with the shank: a quarter turn about y (toes down), q = (0, ±sin45, 0, cos45).
  EXPECT_NEAR(std::abs(bent.rotation.y), std::sqrt(0.5), kTol);
  EXPECT_NEAR(std::abs(bent.rotation.w), std::sqrt(0.5), kTol);
}

TEST(RobotModel, HipFlexedNinetyDegreesPointsTheStraightLegForward) {
  const RobotModel model = RobotModel::from_file(kUrdf);
  const LeftLeg leg;
  const FrameTransform foot = model.pose_in_base("l_foot", {{"l_hip_pitch", std::numbers::pi / 2}});
  EXPECT_NEAR(foot.translation.x, leg.hip.x + leg.thigh + leg.shank, kTol);
  EXPECT_NEAR(foot.translation.z, leg.hip.z, kTol);
}

TEST(RobotModel, TheKneeTransformCarriesTheBend) {
  // The knee's own transform (thigh -> shank): at the knee origin, rotated about the URDF's axis.
  const RobotModel model = RobotModel::from_file(kUrdf);
  const double angle = 0.7;
  const FrameTransform knee = find(model.transforms({{"l_knee_pitch", angle}}), "l_shank");
  EXPECT_EQ(knee.parent_frame_id, "l_thigh");
  const urdf::Vector3 axis = urdf_model()->getJoint("l_knee_pitch")->axis;
  EXPECT_NEAR(knee.translation.z, origin("l_knee_pitch").z, kTol);
  EXPECT_NEAR(knee.rotation.x, axis.x * std::sin(angle / 2), kTol);
  EXPECT_NEAR(knee.rotation.y, axis.y * std::sin(angle / 2), kTol);
  EXPECT_NEAR(knee.rotation.z, axis.z * std::sin(angle / 2), kTol);
  EXPECT_NEAR(knee.rotation.w, std::cos(angle / 2), kTol);
}

TEST(RobotModel, BasePoseIsTheWorldToPelvisTransform) {
  const RobotModel model = RobotModel::from_file(kUrdf);
  const BasePose base{{0.1, -0.2, 0.78}, 0.0, 0.0, std::numbers::pi / 2};
  const FrameTransform world = model.transforms({}, base)[0];
  EXPECT_EQ(world.parent_frame_id, "world");
  EXPECT_EQ(world.child_frame_id, "pelvis");
  EXPECT_NEAR(world.translation.x, 0.1, kTol);
  EXPECT_NEAR(world.translation.y, -0.2, kTol);
  EXPECT_NEAR(world.translation.z, 0.78, kTol);
  EXPECT_NEAR(world.rotation.z, std::sqrt(0.5), kTol);
  EXPECT_NEAR(world.rotation.w, std::sqrt(0.5), kTol);

  // Roll then pitch then yaw about fixed axes: R = Rz Ry Rx, so roll alone turns about x.
  const FrameTransform rolled = model.transforms({}, {{}, 0.4, 0.0, 0.0})[0];
  EXPECT_NEAR(rolled.rotation.x, std::sin(0.2), kTol);
  EXPECT_NEAR(rolled.rotation.w, std::cos(0.2), kTol);
}

TEST(RobotModel, HalOrderedAnglesGiveTheSamePosesAsNamedOnes) {
  const RobotModel model = RobotModel::from_file(kUrdf);
  const std::vector<std::string> hal = hal_joint_names();
  std::mt19937 random(7);
  std::uniform_real_distribution<double> angle(-1.5, 1.5);
  std::vector<double> positions;
  std::map<std::string, double> by_name;
  for (const std::string& name : hal) by_name[name] = positions.emplace_back(angle(random));
  const BasePose base{{0.0, 0.0, 0.7}, 0.05, -0.1, 0.3};

  std::vector<FrameTransform> hal_ordered = model.frame_transforms();
  model.update(model.order(hal), positions, base, hal_ordered);
  const std::vector<FrameTransform> named = model.transforms(by_name, base);
  ASSERT_EQ(hal_ordered.size(), named.size());
  for (std::size_t i = 0; i < named.size(); ++i) {
    EXPECT_EQ(hal_ordered[i].child_frame_id, named[i].child_frame_id);
    EXPECT_DOUBLE_EQ(hal_ordered[i].translation.x, named[i].translation.x);
    EXPECT_DOUBLE_EQ(hal_ordered[i].rotation.w, named[i].rotation.w);
    EXPECT_NEAR(norm(named[i].rotation), 1.0, 1e-12) << named[i].child_frame_id;
  }
}

TEST(RobotModel, UnmatchedNamesAreDroppedAndUnreachedJointsStayAtZero) {
  const RobotModel model = RobotModel::from_file(kUrdf);
  const std::vector<std::string> names{"tail_wag", "l_knee_pitch"};
  const JointOrder order = model.order(names);
  EXPECT_EQ(order.unmatched(), std::vector<std::string>{"tail_wag"});
  EXPECT_EQ(order.unreached().size(), 20u);
  std::vector<FrameTransform> poses = model.frame_transforms();
  const std::vector<double> positions{3.0, 0.7};
  model.update(order, positions, {}, poses);
  const std::vector<FrameTransform> expected = model.transforms({{"l_knee_pitch", 0.7}});
  for (std::size_t i = 0; i < poses.size(); ++i)
    EXPECT_DOUBLE_EQ(poses[i].rotation.y, expected[i].rotation.y) << poses[i].child_frame_id;
}

TEST(RobotModel, UnknownNamesAreRefusedWhereTheCallerNamesThem) {
  const RobotModel model = RobotModel::from_file(kUrdf);
  EXPECT_THROW(model.transforms({{"tail_wag", 1.0}}), std::invalid_argument);
  EXPECT_THROW(model.pose_in_base("tail", {}), std::invalid_argument);
}

TEST(RobotModel, ErrorsNameTheFile) {
  try {
    RobotModel::from_file("/nonexistent/robot.urdf");
    FAIL() << "no error";
  } catch (const ModelError& error) {
    EXPECT_NE(std::string(error.what()).find("/nonexistent/robot.urdf"), std::string::npos);
  }
  try {
    RobotModel::from_text("<robot name='x'><link name='a'/>", "broken.urdf");
    FAIL() << "no error";
  } catch (const ModelError& error) {
    EXPECT_NE(std::string(error.what()).find("broken.urdf"), std::string::npos);
  }
}

TEST(RobotModel, AFloatingJointBelowTheBaseIsRefusedByName) {
  const std::string urdf = R"(<robot name="r"><link name="a"/><link name="b"/><link name="c"/>
    <joint name="ab" type="fixed"><parent link="a"/><child link="b"/></joint>
    <joint name="loose" type="floating"><parent link="b"/><child link="c"/></joint></robot>)";
  try {
    RobotModel::from_text(urdf, "loose.urdf");
    FAIL() << "no error";
  } catch (const ModelError& error) {
    EXPECT_NE(std::string(error.what()).find("loose.urdf"), std::string::npos);
    EXPECT_NE(std::string(error.what()).find("'loose'"), std::string::npos);
  }
}

TEST(RobotModel, AFixedBaseModelMovesInAWorldFrameOfItsOwn) {
  const std::string urdf = R"(<robot name="r"><link name="base"/><link name="arm"/>
    <joint name="j" type="revolute"><parent link="base"/><child link="arm"/>
      <origin xyz="0 0 1"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="1" velocity="1"/>
    </joint></robot>)";
  const RobotModel model = RobotModel::from_text(urdf, "arm.urdf");
  EXPECT_EQ(model.world_frame(), "world");
  EXPECT_EQ(model.base_frame(), "base");
  EXPECT_EQ(model.joint_names(), std::vector<std::string>{"j"});
  EXPECT_EQ(model.frame_transforms().size(), 2u);
}

}  // namespace
}  // namespace jointd::kinematics

namespace jointd::kinematics {
namespace {

// Angles in an outside order that is not the model's, with a name the model lacks in it ("tail").
const std::vector<std::string> kOutsideNames{"r_knee_pitch", "l_ankle_pitch",   "tail",
                                             "l_hip_pitch",  "l_knee_pitch",    "r_hip_roll",
                                             "l_ankle_roll", "l_shoulder_pitch"};
const std::vector<double> kOutsideAngles{0.4, -0.3, 9.0, 0.5, 0.8, 0.1, 0.05, 0.7};

std::map<std::string, double> outside_by_name() {
  std::map<std::string, double> by_name;
  for (std::size_t i = 0; i < kOutsideNames.size(); ++i)
    if (kOutsideNames[i] != "tail") by_name[kOutsideNames[i]] = kOutsideAngles[i];
  return by_name;
}

// The feet's chains for the balance estimate agree with KDL's tree solver, for angles given in an
// outside order.
TEST(RobotModel, FootKinematicsAgreesWithTheTreeSolver) {
  const RobotModel model = RobotModel::from_file(kUrdf);
  const std::vector<std::string> links{"l_foot", "r_foot"};
  const auto feet = model.foot_kinematics(links, model.order(kOutsideNames));
  ASSERT_EQ(feet->feet(), 2u);
  std::vector<balance::Pose> poses(2);
  feet->foot_poses(kOutsideAngles, poses);
  const std::map<std::string, double> by_name = outside_by_name();
  for (std::size_t f = 0; f < 2; ++f) {
    const FrameTransform expected = model.pose_in_base(links[f], by_name);
    EXPECT_NEAR(poses[f].translation[0], expected.translation.x, kTol);
    EXPECT_NEAR(poses[f].translation[1], expected.translation.y, kTol);
    EXPECT_NEAR(poses[f].translation[2], expected.translation.z, kTol);
    // The rotation's trace gives the quaternion's w: 1 + 2 cos(angle) = trace.
    const auto& r = poses[f].rotation;
    const double w = std::sqrt(std::max(0.0, 1 + r[0] + r[4] + r[8])) / 2;
    EXPECT_NEAR(w, std::abs(expected.rotation.w), 1e-9);
    EXPECT_NEAR((r[7] - r[5]) / (4 * w), expected.rotation.x * (expected.rotation.w < 0 ? -1 : 1),
                1e-9);
  }
  EXPECT_THROW(model.foot_kinematics(std::vector<std::string>{"hoof"}, model.order(kOutsideNames)),
               ModelError);
}

// The feet's model gives the balance estimate the whole body's centre of mass: every link's mass
// at its inertial origin, placed by KDL's tree solver and the URDF read with urdfdom here, for
// angles in an outside order.
TEST(RobotModel, TheFeetsModelGivesTheBodysCentreOfMass) {
  const RobotModel model = RobotModel::from_file(kUrdf);
  const auto feet = model.foot_kinematics(std::vector<std::string>{"l_foot", "r_foot"},
                                          model.order(kOutsideNames));
  std::array<double, 3> com{};
  ASSERT_TRUE(feet->centre_of_mass(kOutsideAngles, com));
  const std::map<std::string, double> by_name = outside_by_name();
  const urdf::ModelInterfaceSharedPtr urdf = urdf_model();
  double mass = 0;
  std::array<double, 3> sum{};
  for (const auto& [name, link] : urdf->links_) {
    if (!link->inertial || name == model.world_frame()) continue;
    const urdf::Vector3 c = link->inertial->origin.position;
    std::array<double, 3> p{c.x, c.y, c.z};
    if (name != model.base_frame()) {
      const FrameTransform pose = model.pose_in_base(name, by_name);
      const Quaternion& q = pose.rotation;  // p = q c q* + t
      const double tx = 2 * (q.y * c.z - q.z * c.y), ty = 2 * (q.z * c.x - q.x * c.z),
                   tz = 2 * (q.x * c.y - q.y * c.x);
      p = {c.x + q.w * tx + (q.y * tz - q.z * ty) + pose.translation.x,
           c.y + q.w * ty + (q.z * tx - q.x * tz) + pose.translation.y,
           c.z + q.w * tz + (q.x * ty - q.y * tx) + pose.translation.z};
    }
    mass += link->inertial->mass;
    for (int k = 0; k < 3; ++k) sum[k] += link->inertial->mass * p[k];
  }
  ASSERT_GT(mass, 30.0);
  EXPECT_NEAR(model.mass(), mass, 1e-9);
  for (int k = 0; k < 3; ++k) EXPECT_NEAR(com[k], sum[k] / mass, 1e-9) << "axis " << k;
  const Vector3 whole = model.centre_of_mass(model.order(kOutsideNames), kOutsideAngles);
  EXPECT_EQ(whole.x, com[0]);
  EXPECT_EQ(whole.z, com[2]);
}

}  // namespace
}  // namespace jointd::kinematics
