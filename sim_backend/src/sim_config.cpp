#include "sim_config.hpp"

#include <jointd/settings/read_fields.hpp>

#include <algorithm>
#include <limits>
#include <numbers>

namespace jointd::sim {

namespace {

constexpr double kHuge = 1e12;

Vec3 vec3(const settings::ConfigReader& node, double min, double max) {
  const std::vector<double> v = node.numbers(3, min, max);
  return {v[0], v[1], v[2]};
}

double positive(const settings::ConfigReader& node, double max) {
  const double value = node.number(0, max);
  if (value <= 0) node.fail("expected a value above 0");
  return value;
}

MotorParameters parse_motor(const settings::ConfigReader& node) {
  node.allow_only({"supply_voltage", "torque_constant", "resistance", "gear_ratio",
                   "gear_efficiency", "rotor_inertia", "current_limit", "viscous_friction",
                   "coulomb_friction", "coulomb_velocity"});
  MotorParameters m;
  m.supply_voltage = positive(node["supply_voltage"], 1000);
  m.torque_constant = positive(node["torque_constant"], 10);
  m.resistance = positive(node["resistance"], 1e4);
  m.gear_ratio = positive(node["gear_ratio"], 1e5);
  m.gear_efficiency = positive(node["gear_efficiency"], 1);
  m.rotor_inertia = node["rotor_inertia"].number(0, 1);
  m.current_limit = positive(node["current_limit"], 1000);
  m.viscous_friction = node["viscous_friction"].number(0, 1e4);
  m.coulomb_friction = node["coulomb_friction"].number(0, 1e4);
  m.coulomb_velocity = positive(node["coulomb_velocity"], 1e3);
  return m;
}

ServoParameters parse_servo(const settings::ConfigReader& node) {
  node.allow_only({"stiffness", "damping", "torque_limit", "reflected_inertia", "torque_per_amp"});
  ServoParameters s;
  s.stiffness = positive(node["stiffness"], 1e6);
  s.damping = node["damping"].number(0, 1e6);
  s.torque_limit = positive(node["torque_limit"], 1e4);
  s.reflected_inertia = node["reflected_inertia"].number(0, 100);
  s.torque_per_amp = positive(node["torque_per_amp"], 1e4);
  return s;
}

ContactParameters parse_contact(const settings::ConfigReader& node) {
  node.allow_only({"floor_height", "stiffness", "dissipation", "static_friction",
                   "dynamic_friction", "transition_velocity"});
  ContactParameters c;
  c.floor_height = node["floor_height"].number(-1e3, 1e3);
  c.stiffness = positive(node["stiffness"], kHuge);
  c.dissipation = node["dissipation"].number(0, 1e3);
  c.static_friction = node["static_friction"].number(0, 10);
  c.dynamic_friction = node["dynamic_friction"].number(0, 10);
  if (c.dynamic_friction > c.static_friction) {
    node["dynamic_friction"].fail("expected at most static_friction");
  }
  c.transition_velocity = positive(node["transition_velocity"], 10);
  return c;
}

SensorParameters parse_sensors(const settings::ConfigReader& node) {
  node.allow_only({"encoder_lines", "velocity_filter", "current_resolution", "servo_resolution",
                   "encoder_noise_deg"});
  SensorParameters s;
  s.encoder_lines = positive(node["encoder_lines"], 1e7);
  s.velocity_filter = positive(node["velocity_filter"], 1);
  s.current_resolution = positive(node["current_resolution"], 100);
  s.servo_resolution = positive(node["servo_resolution"], 1);
  s.encoder_noise = node["encoder_noise_deg"].number_or(0, 0, 10) * std::numbers::pi / 180;
  return s;
}

CanParameters parse_can(const settings::ConfigReader& node) {
  node.allow_only({"sensor_delay_ticks", "command_latency_ticks", "frame_loss_probability",
                   "stale_limit_ticks"});
  CanParameters c;
  c.sensor_delay_ticks = static_cast<int>(node["sensor_delay_ticks"].integer(0, 1000));
  c.command_latency_ticks = static_cast<int>(node["command_latency_ticks"].integer(0, 1000));
  c.frame_loss_probability = node["frame_loss_probability"].number(0, 1);
  c.stale_limit_ticks = static_cast<int>(node["stale_limit_ticks"].integer(0, 1000000));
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
      hal["sim"]["model"].fail("link '" + link.name + "' has " +
                               std::to_string(link.spheres.size()) +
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

SimConfig parse_sim_config(const settings::ConfigReader& hal,
                           std::span<const hal::JointInfo> joints) {
  const settings::ConfigReader sim = hal["sim"];
  sim.allow_only({"model", "substeps", "gravity", "fixed_base", "base_height", "initial_posture",
                  "motor", "servo", "joint_stop", "contact", "sensors", "foot_sensors", "can",
                  "events", "seed"});
  SimConfig config;
  sim["model"].require_readable(sim["model"].path_value(), "the robot's URDF");
  config.robot = load_robot_description(sim["model"].path_value());
  config.drives = match_joints(hal, sim["model"], config.robot, joints);
  config.substeps = static_cast<int>(sim["substeps"].integer(1, 1000));
  config.gravity = sim["gravity"].number(0, 100);
  config.fixed_base = sim["fixed_base"].boolean_or(false);
  if (config.fixed_base) {
    config.base_height = sim["base_height"].number(-1e3, 1e3);
  } else if (sim["base_height"].defined()) {
    sim["base_height"].fail("applies only with fixed_base: true (a free robot stands on its feet)");
  }
  config.initial_posture = parse_posture(sim["initial_posture"], joints);
  config.motor = parse_motor(sim["motor"]);
  config.servo = parse_servo(sim["servo"]);
  const settings::ConfigReader stop = sim["joint_stop"];
  stop.allow_only({"stiffness", "damping"});
  config.joint_stop.stiffness = stop["stiffness"].number(0, kHuge);
  config.joint_stop.damping = stop["damping"].number(0, kHuge);
  config.contact = parse_contact(sim["contact"]);
  config.sensors = parse_sensors(sim["sensors"]);
  config.can = parse_can(sim["can"]);
  const settings::ConfigReader events = sim["events"];
  if (events.defined()) {
    events.require_sequence();
    for (std::size_t i = 0; i < events.size(); ++i) {
      config.events.push_back(parse_event(events[i], config.robot));
    }
  }
  std::stable_sort(config.events.begin(), config.events.end(),
                   [](const SimEvent& a, const SimEvent& b) { return a.at < b.at; });
  config.seed =
      static_cast<std::uint64_t>(sim["seed"].integer_or(1, 0, std::numeric_limits<long>::max()));
  return config;
}

}  // namespace jointd::sim
