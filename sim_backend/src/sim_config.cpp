#include "sim_config.hpp"

#include <jointd/settings/field_table.hpp>

#include <jointd/settings/read_fields.hpp>
#include <jointd/sim/sim_backend.hpp>

#include <algorithm>
#include <limits>
#include <tuple>

namespace jointd::sim {

namespace {

Vec3 vec3(const settings::ConfigReader& node, double min, double max) {
  const std::vector<double> v = node.numbers(3, min, max);
  return {v[0], v[1], v[2]};
}

double positive(const settings::ConfigReader& node, double max) {
  const double value = node.number(0, max);
  if (value <= 0) node.fail(settings::above(0));
  return value;
}

template <class Parameters>
Parameters parse_parameters(const settings::ConfigReader& node) {
  Parameters parameters;
  settings::read_fields(node, parameters);
  return parameters;
}

ContactParameters parse_contact(const settings::ConfigReader& node) {
  const auto c = parse_parameters<ContactParameters>(node);
  if (c.dynamic_friction > c.static_friction) {
    node["dynamic_friction"].fail("expected at most static_friction");
  }
  return c;
}

std::size_t link_named(const settings::ConfigReader& node, const RobotDescription& robot) {
  const std::string name = node.text();
  const std::size_t link = robot.find_link(name);
  if (link == robot.links.size()) {
    node.fail("no link '" + name + "' in " + robot.file.string());
  }
  return link;
}

SimEvent parse_event(const settings::ConfigReader& node, const RobotDescription& robot) {
  node.require_map();
  SimEvent event;
  const std::size_t kind = node["type"].choice({"payload", "push", "friction"});
  event.kind = static_cast<EventKind>(kind);
  event.at = node["at"].number(0, kHuge);
  switch (event.kind) {
    case EventKind::kPayload: {
      node.allow_only({"type", "at", "mass", "links", "point"});
      event.payload.mass = node["mass"].number(0, 1e4);
      const settings::ConfigReader links = node["links"];
      links.require_sequence();
      if (links.size() == 0) links.fail("expected at least one link");
      for (std::size_t i = 0; i < links.size(); ++i) {
        event.payload.links.push_back(link_named(links[i], robot));
      }
      event.payload.point = vec3(node["point"], -10, 10);
      break;
    }
    case EventKind::kPush:
      node.allow_only({"type", "at", "link", "force", "duration"});
      event.push.link = link_named(node["link"], robot);
      event.push.force = vec3(node["force"], -1e5, 1e5);
      event.push.duration = positive(node["duration"], kHuge);
      break;
    case EventKind::kFriction:
      node.allow_only({"type", "at", "static", "dynamic"});
      event.friction.static_friction = node["static"].number(0, 10);
      event.friction.dynamic_friction = node["dynamic"].number(0, 10);
      if (event.friction.dynamic_friction > event.friction.static_friction) {
        node["dynamic"].fail("expected at most static");
      }
      break;
  }
  return event;
}

// Every joint of the map must move a revolute joint of the model within its limits, and every
// revolute joint of the model must be driven: a misspelt name would otherwise go limp silently.
std::vector<JointDrive> match_joints(const settings::ConfigReader& hal,
                                     const settings::ConfigReader& model,
                                     const RobotDescription& robot,
                                     std::span<const hal::JointInfo> joints) {
  std::vector<JointDrive> drives;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const settings::ConfigReader entry = hal["joints"][j];
    const std::size_t link = robot.find_joint(joints[j].name);
    if (link == robot.links.size() || robot.links[link].joint_type != JointType::kRevolute) {
      entry["name"].fail("no revolute joint '" + joints[j].name + "' in " + robot.file.string());
    }
    const LinkDescription& moved = robot.links[link];
    if (moved.limited &&
        (joints[j].position_min < moved.lower || joints[j].position_max > moved.upper)) {
      entry["range"].fail("exceeds the model's limits [" + std::to_string(moved.lower) + ", " +
                          std::to_string(moved.upper) + "] of joint '" + moved.joint + "'");
    }
    drives.push_back({link, joints[j].actuator == hal::ActuatorKind::kDcMotor});
  }
  for (std::size_t link = 0; link < robot.links.size(); ++link) {
    const bool driven = std::any_of(drives.begin(), drives.end(),
                                    [&](const JointDrive& d) { return d.link == link; });
    if (robot.links[link].joint_type == JointType::kRevolute && !driven) {
      model.fail("joint '" + robot.links[link].joint + "' of the model has no entry in hal.joints");
    }
  }
  return drives;
}

std::vector<double> parse_posture(const settings::ConfigReader& node,
                                  std::span<const hal::JointInfo> joints) {
  std::vector<double> posture(joints.size(), 0.0);
  for (std::size_t j = 0; j < joints.size(); ++j) {
    posture[j] = std::clamp(0.0, joints[j].position_min, joints[j].position_max);
  }
  if (!node.defined()) return posture;
  for (const std::string& name : node.keys()) {
    const auto found = std::find_if(joints.begin(), joints.end(),
                                    [&](const hal::JointInfo& j) { return j.name == name; });
    if (found == joints.end()) node[name].fail("no joint '" + name + "' in hal.joints");
    posture[static_cast<std::size_t>(found - joints.begin())] =
        node[name].number(found->position_min, found->position_max);
  }
  return posture;
}

}  // namespace

FootSensorSettings parse_foot_sensors(const settings::ConfigReader& hal) {
  FootSensorSettings sensors;
  settings::read_fields(hal["sim"]["foot_sensors"], sensors);
  return sensors;
}

std::vector<hal::FootInfo> foot_cells(const settings::ConfigReader& hal, const SimConfig& config,
                                      const FootSensorSettings& sensors) {
  std::vector<hal::FootInfo> feet;
  for (const LinkDescription& link : config.robot.links) {
    if (link.spheres.empty()) continue;
    if (link.spheres.size() > hal::kMaxFootCells) {
      hal["urdf"].fail("link '" + link.name + "' has " + std::to_string(link.spheres.size()) +
                       " contact spheres: a foot has at most " +
                       std::to_string(hal::kMaxFootCells) + " load cells");
    }
    hal::FootInfo foot{link.name, link.name, link.spheres.size(), {}, sensors.saturation_n};
    for (std::size_t c = 0; c < link.spheres.size(); ++c) {
      const ContactSphere& sphere = link.spheres[c];
      foot.cell_position[c] = {sphere.center[0], sphere.center[1],
                               sphere.center[2] - sphere.radius};
    }
    feet.push_back(std::move(foot));
  }
  return feet;
}

SimConfig parse_sim_config(const settings::ConfigReader& hal, const hal::HalConfig& shared) {
  const std::span<const hal::JointInfo> joints = shared.joints;
  const settings::ConfigReader sim = hal["sim"];
  sim.refuse_moved("model", "hal.urdf", hal::kUrdfNamedOnce);
  SimSettings scenario;
  settings::read_fields(sim, scenario, kSimExtraKeys);
  if (shared.urdf.empty())
    hal["urdf"].fail("missing (expected the robot's URDF, the model simulated)");
  SimConfig config;
  config.robot = load_robot_description(shared.urdf);  // hal.urdf: readable (parse_hal_config)
  config.drives = match_joints(hal, hal["urdf"], config.robot, joints);
  config.substeps = scenario.substeps;
  config.gravity = scenario.gravity;
  config.fixed_base = scenario.fixed_base;
  config.base_height = scenario.base_height;
  config.seed = scenario.seed;
  if (config.fixed_base && !sim["base_height"].defined()) {
    sim["base_height"].fail("missing (expected the pinned pelvis's height with fixed_base: true)");
  } else if (!config.fixed_base && sim["base_height"].defined()) {
    sim["base_height"].fail("applies only with fixed_base: true (a free robot stands on its feet)");
  }
  config.initial_posture = parse_posture(sim["initial_posture"], joints);
  config.motor = parse_parameters<MotorParameters>(sim["motor"]);
  config.servo = parse_parameters<ServoParameters>(sim["servo"]);
  config.joint_stop = parse_parameters<JointStopParameters>(sim["joint_stop"]);
  config.contact = parse_contact(sim["contact"]);
  config.sensors = parse_parameters<SensorParameters>(sim["sensors"]);
  config.can = parse_parameters<CanParameters>(sim["can"]);
  const settings::ConfigReader events = sim["events"];
  if (events.defined()) {
    events.require_sequence();
    for (std::size_t i = 0; i < events.size(); ++i) {
      config.events.push_back(parse_event(events[i], config.robot));
    }
  }
  std::stable_sort(config.events.begin(), config.events.end(),
                   [](const SimEvent& a, const SimEvent& b) { return a.at < b.at; });
  return config;
}

std::string config_reference() {
  return settings::section_table<SimSettings>(
             "hal.sim",
             "The simulated GuRoo of the `sim` and `mujoco` backends (docs/guroo-model.md: the "
             "sources of every figure in config/hal/guroo.yaml). Every physical parameter is "
             "required: the YAML is the one place it lives.",
             kSimExtraKeys) +
         settings::section_table<MotorParameters>(
             "hal.sim.motor",
             "Every dc_motor joint: a Maxon RE32-class motor with a planetary "
             "gearhead, driven in volts.") +
         settings::section_table<ServoParameters>(
             "hal.sim.servo", "Every servo joint: a position servo with its own internal loop.") +
         settings::section_table<JointStopParameters>(
             "hal.sim.joint_stop", "The hard stops at the model's joint limits.") +
         settings::section_table<ContactParameters>("hal.sim.contact",
                                                    "The feet's contact spheres against the floor: "
                                                    "Hunt–Crossley with Stribeck friction.") +
         settings::section_table<SensorParameters>("hal.sim.sensors",
                                                   "What the board firmware measures.") +
         settings::section_table<FootSensorSettings>(
             "hal.sim.foot_sensors",
             "The simulated feet's load cells: a cell per contact sphere of each foot link, "
             "reading that sphere's normal force (docs/guroo-model.md).") +
         settings::section_table<CanParameters>("hal.sim.can",
                                                "The bus between the daemon and the boards.") +
         settings::section_table<settings::NoFields>(
             "hal.sim.events[]",
             "A disturbance at a time (`type` and `at`, then the keys of its type); sorted by "
             "time.",
             kEventKeys);
}

}  // namespace jointd::sim
