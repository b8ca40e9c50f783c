#include "config/daemon_config.hpp"

#include <grp.h>
#include <pwd.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <charconv>
#include <cstdlib>
#include <optional>
#include <sstream>
#include <tuple>

#include <jointd/hal/joint_map.hpp>
#include <jointd/settings/read_fields.hpp>
#include <jointd/settings/spelling.hpp>

#include "core/control_loop.hpp"
#include "loader/params.hpp"
#include "loader/plugin_loader.hpp"

namespace jointd::config {

namespace {

std::string joint_names(std::span<const hal::JointInfo> joints) {
  std::string names;
  for (const auto& j : joints) names += (names.empty() ? "" : ", ") + j.name;
  return names;
}

}  // namespace

std::size_t joint_index(std::span<const hal::JointInfo> joints, const settings::ConfigReader& where,
                        const std::string& name) {
  const auto found = std::find_if(joints.begin(), joints.end(),
                                  [&](const hal::JointInfo& j) { return j.name == name; });
  if (found == joints.end()) {
    std::vector<std::string> names;
    for (const hal::JointInfo& joint : joints) names.push_back(joint.name);
    where.fail("'" + name + "' is not a joint of the HAL config" +
               settings::did_you_mean(name, names) + " (joints: " + joint_names(joints) + ")");
  }
  return static_cast<std::size_t>(found - joints.begin());
}

namespace {

// `hal.urdf`, which the HAL checks is readable when it is configured.
std::filesystem::path robot_urdf(const settings::Document& document) {
  hal::HalConfig hal;
  settings::read_declared(settings::ConfigReader(document.section("hal"), "hal"), "urdf", hal);
  return hal.urdf;
}

// The first folder of a systemd directory variable ($STATE_DIRECTORY, $RUNTIME_DIRECTORY: a
// colon-separated list), or empty when it is not set.
std::filesystem::path systemd_directory(const char* variable) {
  const char* value = std::getenv(variable);
  if (value == nullptr) return {};
  const std::string_view list(value);
  return std::filesystem::path(list.substr(0, list.find(':')));
}

// A user or group given by number or by name; `lookup` resolves a name, nullopt if unknown.
template <class Id, class Lookup>
Id account_id(const settings::ConfigReader& at, const char* what, Lookup lookup) {
  const std::string text = at.text();
  Id id{};
  const auto [end, error] = std::from_chars(text.data(), text.data() + text.size(), id);
  if (error == std::errc() && end == text.data() + text.size()) return id;
  if (const std::optional<Id> found = lookup(text)) return *found;
  at.fail("'" + text + "' is not a " + what + " of this system (give a name or a number)");
}

std::optional<uid_t> user_named(const std::string& name) {
  struct passwd entry {};
  struct passwd* found = nullptr;
  std::array<char, 4096> buffer{};
  if (::getpwnam_r(name.c_str(), &entry, buffer.data(), buffer.size(), &found) != 0 ||
      found == nullptr) {
    return std::nullopt;
  }
  return found->pw_uid;
}

std::optional<gid_t> group_named(const std::string& name) {
  struct group entry {};
  struct group* found = nullptr;
  std::array<char, 4096> buffer{};
  if (::getgrnam_r(name.c_str(), &entry, buffer.data(), buffer.size(), &found) != 0 ||
      found == nullptr) {
    return std::nullopt;
  }
  return found->gr_gid;
}

template <class Id, class Lookup>
std::vector<Id> account_ids(const settings::ConfigReader& list, const char* what, Lookup lookup) {
  if (!list.is_sequence())
    list.fail(std::string("expected a list of ") + what + " names or numbers");
  std::vector<Id> ids;
  for (std::size_t i = 0; i < list.size(); ++i)
    ids.push_back(account_id<Id>(list[i], what, lookup));
  return ids;
}

control::ControlSettings parse_control(const settings::ConfigReader& control) {
  control::ControlSettings settings;
  const std::filesystem::path runtime_dir = systemd_directory("RUNTIME_DIRECTORY");
  if (!runtime_dir.empty()) settings.socket = runtime_dir / "control.sock";
  settings.group = ::getegid();
  settings::read_fields(control, settings, kControlExtraKeys);
  if (control["group"].defined()) {
    settings.group = account_id<gid_t>(control["group"], "group", group_named);
  }
  if (control["allow_uids"].defined()) {
    settings.allow_uids = account_ids<uid_t>(control["allow_uids"], "user", user_named);
  }
  if (control["allow_gids"].defined()) {
    settings.allow_gids = account_ids<gid_t>(control["allow_gids"], "group", group_named);
  } else {
    settings.allow_gids = {settings.group};
  }
  if (control["operator_group"].defined()) {
    settings.operator_group = account_id<gid_t>(control["operator_group"], "group", group_named);
  }
  if (settings.operator_slots >= settings.max_clients) {
    control["operator_slots"].fail(std::to_string(settings.operator_slots) +
                                   " slots kept for operators leave none of max_clients (" +
                                   std::to_string(settings.max_clients) + ") for read-only peers");
  }
  return settings;
}

}  // namespace

DaemonSettings parse_daemon_settings(const settings::Document& document) {
  const settings::ConfigReader daemon(document.section("daemon"), "daemon");
  DaemonSettings settings;
  settings.state_dir = systemd_directory("STATE_DIRECTORY");
  settings::read_fields(daemon, settings, kDaemonExtraKeys);
  if (daemon["plugin_dirs"].defined()) {
    const settings::ConfigReader dirs = daemon["plugin_dirs"];
    for (std::size_t i = 0; i < dirs.text_list().size(); ++i) {
      settings.plugin_dirs.push_back(dirs[i].path_value());
    }
  }
  if (daemon["cpus"].defined()) {
    const settings::ConfigReader cpus = daemon["cpus"];
    if (!cpus.is_sequence()) cpus.fail("expected a list of CPU numbers");
    for (std::size_t i = 0; i < cpus.size(); ++i) {
      settings.cpus.push_back(static_cast<int>(cpus[i].integer(0, 1023)));
    }
  }
  settings.control = parse_control(daemon["control"]);
  settings::read_fields(daemon["stage_timing"], settings.stage_timing);
  const settings::ConfigReader foxglove = daemon["foxglove"];
  foxglove.refuse_moved("urdf", "hal.urdf", hal::kUrdfNamedOnce);
  settings::read_fields(foxglove, settings.foxglove);
  if (!settings.foxglove.listen.empty() && !live::parse_endpoint(settings.foxglove.listen)) {
    foxglove["listen"].fail("'" + settings.foxglove.listen +
                            "' is not address:port (e.g. 127.0.0.1:8765, [::1]:8765)");
  }
  if (foxglove["parameters"].defined()) foxglove["parameters"].choice({"off", "read", "write"});
  settings.foxglove.urdf = robot_urdf(document);
  return settings;
}

namespace {

double rate_hz(double period_s) {
  return 1.0 / period_s;
}

}  // namespace

void check_telemetry_rate(const settings::Document& document, const DaemonSettings& settings,
                          double trajectory_period_s) {
  const settings::ConfigReader rate =
      settings::ConfigReader(document.section("daemon"), "daemon")["telemetry_rate_hz"];
  if (!rate.defined() || settings.telemetry_rate_hz <= rate_hz(trajectory_period_s)) return;
  std::ostringstream why;
  why << settings.telemetry_rate_hz << " Hz is above the trajectory rate, "
      << rate_hz(trajectory_period_s) << " Hz (a trajectory tick every " << trajectory_period_s
      << " s, " << core::kTrajectoryDivider << " joint periods): at most one row per tick";
  rate.fail(why.str());
}

std::uint32_t telemetry_every(double telemetry_rate_hz, double trajectory_period_s) {
  if (telemetry_rate_hz <= 0) return 0;
  return static_cast<std::uint32_t>(
      std::max(1.0, rate_hz(trajectory_period_s) / telemetry_rate_hz));
}

core::SupervisorSettings parse_supervisor(const settings::Document& document) {
  core::SupervisorSettings s;
  settings::read_fields(settings::ConfigReader(document.section("supervisor"), "supervisor"), s);
  return s;
}

balance::BalanceSettings parse_balance(const settings::Document& document) {
  balance::BalanceSettings s;
  const settings::ConfigReader section(document.section("balance"), "balance");
  section.refuse_moved("urdf", "hal.urdf", hal::kUrdfNamedOnce);
  settings::read_fields(section, s, {"guard", "stabiliser"});
  s.urdf = robot_urdf(document);
  return s;
}

core::BalanceGuardSettings parse_balance_guard(const settings::Document& document) {
  core::BalanceGuardSettings s;
  settings::read_fields(settings::ConfigReader(document.section("balance"), "balance")["guard"], s);
  return s;
}

core::StabiliserSettings parse_stabiliser(const settings::Document& document) {
  core::StabiliserSettings s;
  settings::read_fields(
      settings::ConfigReader(document.section("balance"), "balance")["stabiliser"], s);
  return s;
}

core::StreamSettings parse_stream_settings(const settings::Document& document,
                                           std::span<const MotionLimits> limits) {
  core::StreamSettings s;
  settings::read_fields(settings::ConfigReader(document.section("setpoints"), "setpoints"), s);
  for (const MotionLimits& joint : limits) s.velocity_limits.push_back(joint.velocity);
  return s;
}

MotionSettings parse_motion_settings(const settings::Document& document) {
  const settings::ConfigReader motion(document.section("motion"), "motion");
  MotionSettings s;
  settings::read_fields(motion, s, kMotionExtraKeys);
  if (motion["start"].defined()) motion["start"].choice({"auto", "on_request"});
  return s;
}

namespace {

// `motion.limits.defaults`, then each joint's own entry.
std::vector<MotionLimits> parse_limits(const settings::ConfigReader& section,
                                       std::span<const hal::JointInfo> joints) {
  MotionLimits defaults;
  settings::read_fields(section["defaults"], defaults);
  std::vector<MotionLimits> limits(joints.size(), defaults);
  if (!section.defined()) return limits;
  for (const std::string& name : section.keys()) {
    if (name == "defaults") continue;
    settings::read_fields(section[name], limits[joint_index(joints, section[name], name)]);
  }
  return limits;
}

}  // namespace

MotionLibrary parse_motions(const settings::Document& document,
                            std::span<const hal::JointInfo> joints) {
  const settings::ConfigReader section(document.section("motion"), "motion");
  const settings::ConfigReader motions = section["motions"];
  if (!motions.defined()) motions.fail("missing: the motions to run, each a motion file");
  const MotionSettings chosen = parse_motion_settings(document);
  MotionLibrary library;
  library.limits = parse_limits(section["limits"], joints);
  const std::vector<MotionLimits>& limits = library.limits;
  library.settle_s = chosen.settle_s;
  for (const std::string& name : motions.keys()) {
    MotionEntry entry;
    settings::read_fields(motions[name], entry);
    if (entry.file.empty()) motions[name].fail("missing: `file`, the motion file");
    motions[name]["file"].require_readable(entry.file, "the motion file");
    library.names.push_back(name);
    library.motions.push_back(
        load_motion_file(entry.file, joints, limits, entry.period_s, robot_urdf(document)));
  }
  if (chosen.run.empty()) {
    if (library.names.size() > 1) section.fail("missing: `run`, the motion the run starts with");
    return library;
  }
  const auto run = std::find(library.names.begin(), library.names.end(), chosen.run);
  if (run == library.names.end()) {
    std::string names;
    for (const std::string& n : library.names) names += (names.empty() ? "" : ", ") + n;
    section["run"].fail("'" + chosen.run + "' is not one of the motions" +
                        settings::did_you_mean(chosen.run, library.names) + " (" + names + ")");
  }
  library.run = static_cast<std::size_t>(run - library.names.begin());
  return library;
}

namespace {

// One layer of joint settings (defaults, a group entry or a joint entry) in the order applied.
struct Layer {
  settings::ConfigReader cursor;
  std::vector<std::size_t> joints;
};

std::vector<std::size_t> group_members(const settings::ConfigReader& groups,
                                       const std::string& name,
                                       std::span<const hal::JointInfo> joints) {
  const settings::ConfigReader group = groups[name];
  std::vector<std::size_t> members;
  for (std::size_t i = 0; i < group.text_list().size(); ++i) {
    members.push_back(joint_index(joints, group[i], group[i].text()));
  }
  return members;
}

}  // namespace

std::map<std::string, std::vector<std::size_t>, std::less<>> parse_joint_groups(
    const settings::Document& document, std::span<const hal::JointInfo> joints) {
  std::map<std::string, std::vector<std::size_t>, std::less<>> named;
  const settings::ConfigReader groups =
      settings::ConfigReader(document.section("joints"), "joints")["groups"];
  if (!groups.defined()) return named;
  for (const std::string& name : groups.keys()) named[name] = group_members(groups, name, joints);
  return named;
}

namespace {

void check_groups(const settings::ConfigReader& groups, std::span<const hal::JointInfo> joints) {
  if (!groups.defined()) return;
  for (const std::string& name : groups.keys()) {
    if (std::any_of(joints.begin(), joints.end(),
                    [&](const hal::JointInfo& j) { return j.name == name; })) {
      groups[name].fail("a group may not be named like a joint");
    }
    group_members(groups, name, joints);  // validates the members
  }
}

// The defaults, then each entry of `settings` (a group or a joint) in file order.
std::vector<Layer> joint_layers(const settings::ConfigReader& section,
                                const settings::ConfigReader& groups,
                                std::span<const hal::JointInfo> joints) {
  std::vector<std::size_t> everyone(joints.size());
  for (std::size_t i = 0; i < everyone.size(); ++i) everyone[i] = i;
  std::vector<Layer> layers;
  if (section["defaults"].defined()) layers.push_back({section["defaults"], everyone});
  const settings::ConfigReader settings = section["settings"];
  if (!settings.defined()) return layers;
  for (const std::string& name : settings.keys()) {
    const bool is_group = groups.defined() && groups[name].defined();
    layers.push_back({settings[name], is_group ? group_members(groups, name, joints)
                                               : std::vector<std::size_t>{
                                                     joint_index(joints, settings[name], name)}});
  }
  return layers;
}

// A layer's keys are JointSpec's fields, `stack` or a plugin name with its parameters: the last
// layer naming a joint's stack is where its stack comes from.
void read_layer(const Layer& layer, const PluginResolver& resolve,
                std::vector<const settings::ConfigReader*>& stack_source,
                std::vector<JointSpec>& specs) {
  layer.cursor.require_map();
  for (std::size_t j : layer.joints) {
    settings::for_each_field<JointSpec>(
        [&](const auto& field) { settings::read_field(layer.cursor[field.key], field, specs[j]); });
  }
  const std::vector<std::string_view> declared = settings::declared_keys<JointSpec>({});
  for (const std::string& key : layer.cursor.keys()) {
    const settings::ConfigReader value = layer.cursor[key];
    if (key == "stack") {
      value.text_list();
      for (std::size_t j : layer.joints) stack_source[j] = &layer.cursor;
    } else if (std::find(declared.begin(), declared.end(), key) != declared.end()) {
      continue;  // read above
    } else {
      try {
        resolve(key);
      } catch (const loader::PluginLoadError& e) {
        value.fail(std::string("no controller plugin of that name: ") + e.what());
      }
      value.require_map();
    }
  }
}

// The stages of `joint`'s stack, in order, the velocity loop last where its actuator needs one.
void read_stack(const settings::ConfigReader& stack, const hal::JointInfo& joint,
                const PluginResolver& resolve, JointSpec& spec) {
  bool joint_rate_seen = false;
  for (std::size_t i = 0; i < stack.size(); ++i) {
    const settings::ConfigReader stage = stack[i];
    StageSpec s;
    s.plugin = stage.text();
    try {
      s.descriptor = &resolve(s.plugin);
    } catch (const loader::PluginLoadError& e) {
      stage.fail(std::string("cannot load controller plugin: ") + e.what());
    }
    if (joint_rate_seen) stage.fail("the 250 Hz velocity-loop controller must come last");
    // Parameters and table files are keyed by the controller's name: two stages would share them.
    if (std::any_of(spec.stack.begin(), spec.stack.end(),
                    [&](const StageSpec& earlier) { return earlier.plugin == s.plugin; })) {
      stage.fail(s.plugin + " is in joint " + joint.name +
                 "'s stack twice: its stages would share one set of parameters and one table "
                 "file; a controller may appear once per stack");
    }
    joint_rate_seen = s.descriptor->rate == JOINTD_RATE_JOINT;
    s.params = loader::default_param_values(*s.descriptor);
    spec.stack.push_back(std::move(s));
  }
  const bool motor = joint.actuator == hal::ActuatorKind::kDcMotor;
  if (motor && !joint_rate_seen) {
    stack.fail("joint " + joint.name +
               " drives a DC motor: its stack needs a velocity-loop controller (e.g. pi) last");
  }
  if (!motor && joint_rate_seen) {
    stack.fail("joint " + joint.name +
               " is a position servo: a velocity-loop controller cannot drive it");
  }
}

// Parameters, layer by layer, for the plugins in joint `j`'s stack.
void read_params(std::span<const Layer> layers, std::size_t j, JointSpec& spec) {
  for (const Layer& layer : layers) {
    if (std::find(layer.joints.begin(), layer.joints.end(), j) == layer.joints.end()) continue;
    for (StageSpec& stage : spec.stack) {
      const settings::ConfigReader params = layer.cursor[stage.plugin];
      if (!params.defined()) continue;
      for (const std::string& name : params.keys()) {
        const std::string problem =
            loader::set_param(*stage.descriptor, stage.params, name, params[name].text());
        if (!problem.empty()) params[name].fail(problem);
      }
    }
  }
}

}  // namespace

std::vector<JointSpec> parse_joints(const settings::Document& document,
                                    std::span<const hal::JointInfo> joints,
                                    const PluginResolver& resolve) {
  const settings::ConfigReader section(document.section("joints"), "joints");
  if (!section.defined()) section.fail("missing: the joints' controller stacks");
  settings::NoFields only_hand_read;
  settings::read_fields(section, only_hand_read, kJointsExtraKeys);
  const settings::ConfigReader groups = section["groups"];
  check_groups(groups, joints);
  const std::vector<Layer> layers = joint_layers(section, groups, joints);

  std::vector<const settings::ConfigReader*> stack_source(joints.size(), nullptr);
  std::vector<JointSpec> specs(joints.size());
  for (const Layer& layer : layers) read_layer(layer, resolve, stack_source, specs);
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (stack_source[j] != nullptr) {
      read_stack((*stack_source[j])["stack"], joints[j], resolve, specs[j]);
    } else if (joints[j].actuator == hal::ActuatorKind::kDcMotor) {
      section.fail("joint " + joints[j].name + " has no stack (set joints.defaults.stack)");
    }
    read_params(layers, j, specs[j]);
  }
  return specs;
}

}  // namespace jointd::config
