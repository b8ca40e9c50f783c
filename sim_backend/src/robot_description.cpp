#include "robot_description.hpp"

#include <jointd/hal/backend.hpp>

#include <console_bridge/console.h>
#include <tinyxml.h>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <sstream>

namespace jointd::sim {

namespace {

// urdfdom reports why it refused a file through console_bridge; keep those words for the error.
class CapturedLog final : public console_bridge::OutputHandler {
 public:
  CapturedLog() : previous_(console_bridge::getOutputHandler()) {
    console_bridge::useOutputHandler(this);
  }
  ~CapturedLog() override { console_bridge::useOutputHandler(previous_); }
  CapturedLog(const CapturedLog&) = delete;
  CapturedLog& operator=(const CapturedLog&) = delete;

  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_ERROR) return;
    if (!errors_.empty()) errors_ += "; ";
    errors_ += text;
  }
  const std::string& errors() const { return errors_; }

 private:
  console_bridge::OutputHandler* previous_;
  std::string errors_;
};

// Line numbers of <link> and <joint> elements by name, so messages point into the file.
class ElementLines {
 public:
  explicit ElementLines(const TiXmlDocument& document) {
    const TiXmlElement* robot = document.RootElement();
    for (const TiXmlElement* e = robot->FirstChildElement(); e; e = e->NextSiblingElement()) {
      const char* name = e->Attribute("name");
      if (name != nullptr) lines_[std::string(e->Value()) + ":" + name] = e->Row();
    }
  }
  int line(std::string_view kind, std::string_view name) const {
    const auto found = lines_.find(std::string(kind) + ":" + std::string(name));
    return found == lines_.end() ? 0 : found->second;
  }

 private:
  std::map<std::string, int> lines_;
};

class Refusal {
 public:
  Refusal(const std::filesystem::path& file, const ElementLines& lines)
      : file_(file.string()), lines_(lines) {}

  [[noreturn]] void fail(std::string_view kind, std::string_view name,
                         std::string_view what) const {
    std::string message = file_;
    const int line = lines_.line(kind, name);
    if (line > 0) message += ":" + std::to_string(line);
    message += ": " + std::string(kind) + " '" + std::string(name) + "': " + std::string(what);
    throw settings::ConfigError(message);
  }

 private:
  std::string file_;
  const ElementLines& lines_;
};

Mat3 rotation_of(const urdf::Rotation& q) {
  const double w = q.w, x = q.x, y = q.y, z = q.z;
  return {1 - 2 * (y * y + z * z), 2 * (x * y - w * z),     2 * (x * z + w * y),
          2 * (x * y + w * z),     1 - 2 * (x * x + z * z), 2 * (y * z - w * x),
          2 * (x * z - w * y),     2 * (y * z + w * x),     1 - 2 * (x * x + y * y)};
}

Vec3 position_of(const urdf::Vector3& v) {
  return {v.x, v.y, v.z};
}

// R I Rᵀ.
Mat3 rotate_tensor(const Mat3& r, const Mat3& inertia) {
  Mat3 result{};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      double sum = 0;
      for (int k = 0; k < 3; ++k) {
        for (int l = 0; l < 3; ++l) sum += r[i * 3 + k] * inertia[k * 3 + l] * r[j * 3 + l];
      }
      result[i * 3 + j] = sum;
    }
  }
  return result;
}

// All principal minors of a symmetric 3x3 matrix at least -tolerance: positive semidefinite.
bool semidefinite(const Mat3& m, double tolerance) {
  const double det2_01 = m[0] * m[4] - m[1] * m[3];
  const double det2_02 = m[0] * m[8] - m[2] * m[6];
  const double det2_12 = m[4] * m[8] - m[5] * m[7];
  const double det3 =
      m[0] * det2_12 - m[1] * (m[3] * m[8] - m[5] * m[6]) + m[2] * (m[3] * m[7] - m[4] * m[6]);
  const double scale = std::max({std::abs(m[0]), std::abs(m[4]), std::abs(m[8])});
  return m[0] >= -tolerance * scale && m[4] >= -tolerance * scale && m[8] >= -tolerance * scale &&
         det2_01 >= -tolerance * scale * scale && det2_02 >= -tolerance * scale * scale &&
         det2_12 >= -tolerance * scale * scale && det3 >= -tolerance * scale * scale * scale;
}

// A rigid body's inertia about its centre of mass: positive definite, and each principal moment
// at most the sum of the other two (½·trace·1 − I is the second-moment tensor, semidefinite).
bool physical_inertia(const Mat3& inertia) {
  constexpr double kTolerance = 1e-9;
  const double trace = inertia[0] + inertia[4] + inertia[8];
  if (!(trace > 0)) return false;
  Mat3 second_moment{};
  for (int i = 0; i < 9; ++i) second_moment[i] = -inertia[i];
  for (int i = 0; i < 3; ++i) second_moment[i * 4] += 0.5 * trace;
  const double det = inertia[0] * (inertia[4] * inertia[8] - inertia[5] * inertia[7]) -
                     inertia[1] * (inertia[3] * inertia[8] - inertia[5] * inertia[6]) +
                     inertia[2] * (inertia[3] * inertia[7] - inertia[4] * inertia[6]);
  return det > 0 && semidefinite(inertia, kTolerance) && semidefinite(second_moment, kTolerance);
}

LinkDescription describe_link(const urdf::Link& link, const Refusal& refusal) {
  LinkDescription out;
  out.name = link.name;
  const auto& inertial = link.inertial;
  if (!inertial || !(inertial->mass > 0)) {
    refusal.fail("link", link.name, "needs an <inertial> with a mass above 0");
  }
  out.mass = inertial->mass;
  const Mat3 frame = rotation_of(inertial->origin.rotation);
  out.com = position_of(inertial->origin.position);
  const Mat3 in_inertial_frame{inertial->ixx, inertial->ixy, inertial->ixz,
                               inertial->ixy, inertial->iyy, inertial->iyz,
                               inertial->ixz, inertial->iyz, inertial->izz};
  out.inertia = rotate_tensor(frame, in_inertial_frame);
  if (!physical_inertia(out.inertia)) {
    refusal.fail("link", link.name,
                 "inertia is not physical (it must be positive definite and each principal "
                 "moment at most the sum of the other two)");
  }
  for (const auto& collision : link.collision_array) {
    const auto sphere = std::dynamic_pointer_cast<urdf::Sphere>(collision->geometry);
    if (!sphere || !(sphere->radius > 0)) {
      refusal.fail("link", link.name,
                   "<collision> must be a sphere of positive radius (the contact model uses "
                   "spheres against the floor)");
    }
    out.spheres.push_back({position_of(collision->origin.position), sphere->radius});
  }
  return out;
}

void describe_joint(const urdf::Joint& joint, LinkDescription& link, const Refusal& refusal) {
  link.joint = joint.name;
  const urdf::Pose& origin = joint.parent_to_joint_origin_transform;
  link.joint_xyz = position_of(origin.position);
  link.joint_rotation = rotation_of(origin.rotation);
  switch (joint.type) {
    case urdf::Joint::REVOLUTE:
    case urdf::Joint::CONTINUOUS: {
      link.joint_type = JointType::kRevolute;
      const Vec3 axis = position_of(joint.axis);
      const double norm = std::sqrt(axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]);
      if (!(norm > 1e-9)) refusal.fail("joint", joint.name, "<axis> is zero");
      link.axis = {axis[0] / norm, axis[1] / norm, axis[2] / norm};
      link.limited = joint.type == urdf::Joint::REVOLUTE;
      if (link.limited) {
        if (!joint.limits || !(joint.limits->lower < joint.limits->upper)) {
          refusal.fail("joint", joint.name, "<limit> needs lower < upper");
        }
        link.lower = joint.limits->lower;
        link.upper = joint.limits->upper;
      }
      break;
    }
    case urdf::Joint::FIXED:
      link.joint_type = JointType::kFixed;
      break;
    case urdf::Joint::FLOATING:
      refusal.fail("joint", joint.name,
                   "a floating joint is allowed only from link 'world' to the base link");
    default:
      refusal.fail("joint", joint.name,
                   "type not supported (use revolute, continuous or fixed; one floating joint "
                   "from 'world' to the base)");
  }
}

}  // namespace

double RobotDescription::total_mass() const {
  double mass = 0;
  for (const LinkDescription& link : links) mass += link.mass;
  return mass;
}

std::size_t RobotDescription::find_link(std::string_view name) const {
  const auto found = std::find_if(links.begin(), links.end(),
                                  [&](const LinkDescription& link) { return link.name == name; });
  return static_cast<std::size_t>(found - links.begin());
}

std::size_t RobotDescription::find_joint(std::string_view joint) const {
  const auto found = std::find_if(links.begin(), links.end(), [&](const LinkDescription& link) {
    return link.parent >= 0 && link.joint == joint;
  });
  return static_cast<std::size_t>(found - links.begin());
}

RobotDescription load_robot_description(const std::filesystem::path& urdf_file) {
  std::ifstream in(urdf_file);
  if (!in) throw settings::ConfigError(urdf_file.string() + ": cannot read the robot model");
  std::stringstream text;
  text << in.rdbuf();

  TiXmlDocument document;
  document.Parse(text.str().c_str());
  if (document.Error()) {
    throw settings::ConfigError(urdf_file.string() + ":" + std::to_string(document.ErrorRow()) +
                                ":" + std::to_string(document.ErrorCol()) +
                                ": not XML: " + document.ErrorDesc());
  }
  if (document.RootElement() == nullptr ||
      std::string_view(document.RootElement()->Value()) != "robot") {
    throw settings::ConfigError(urdf_file.string() + ": not a URDF (no <robot> element)");
  }
  const ElementLines lines(document);
  const Refusal refusal(urdf_file, lines);

  urdf::ModelInterfaceSharedPtr model;
  {
    CapturedLog log;
    model = urdf::parseURDF(text.str());
    if (!model) {
      throw settings::ConfigError(urdf_file.string() + ": not a valid URDF: " +
                                  (log.errors().empty() ? "urdfdom refused it" : log.errors()));
    }
  }

  const urdf::LinkConstSharedPtr root = model->getRoot();
  if (root->name != "world" || root->child_links.size() != 1 ||
      root->child_joints.front()->type != urdf::Joint::FLOATING) {
    refusal.fail("link", root->name,
                 "the root must be link 'world' with one floating joint to the base link");
  }
  if (root->inertial) refusal.fail("link", "world", "is the fixed world: it takes no <inertial>");

  RobotDescription robot;
  robot.name = model->getName();
  robot.file = urdf_file;
  // Breadth-first from the base, so every parent precedes its children.
  std::vector<std::pair<urdf::LinkConstSharedPtr, int>> queue{{root->child_links.front(), -1}};
  for (std::size_t next = 0; next < queue.size(); ++next) {
    const auto [link, parent] = queue[next];
    LinkDescription described = describe_link(*link, refusal);
    described.parent = parent;
    if (parent < 0) {
      described.joint = link->parent_joint->name;
      described.joint_type = JointType::kFloating;
    } else {
      describe_joint(*link->parent_joint, described, refusal);
    }
    robot.links.push_back(std::move(described));
    for (const auto& child : link->child_links) queue.emplace_back(child, static_cast<int>(next));
  }
  return robot;
}

}  // namespace jointd::sim
