// The daemon's configuration sections, read from a Document and validated before anything starts:
// `daemon` (process and RT settings), `motion` (the trajectory), `joints` (each joint's controller
// stack and parameters). The `hal` section belongs to the HAL backend. Every mistake throws
// ConfigError with file:line:column, the key path and what was expected.
//
//   joints:
//     defaults: {stack: [pi], position_gain: 10, pi: {kp: 12}}   # every joint, first
//     groups: {knees: [l_knee_pitch, r_knee_pitch]}
//     settings:                                                 # then these, in order
//       knees: {stack: [fam, pi], fam: {alpha: 0.05}}           # a group ...
//       l_knee_pitch: {pi: {ki: 2}}                             # ... or one joint
#pragma once

#include <jointd/controller_abi.h>
#include <jointd/hal/backend.hpp>
#include <jointd/settings/config_reader.hpp>

#include <filesystem>
#include <functional>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <jointd/settings/document.hpp>
#include "control/control_settings.hpp"
#include "core/learning_supervisor.hpp"
#include "motion/motion.hpp"

namespace jointd::config {

struct DaemonSettings {
  std::vector<std::filesystem::path> plugin_dirs;  // searched before the built-in folders
  int rt_priority = 0;                             // SCHED_FIFO priority, 0 = normal scheduling
  std::vector<int> cpus;                           // affinity of the RT thread
  bool lock_memory = true;
  // Learned tables; defaults to $STATE_DIRECTORY (systemd's StateDirectory=); empty = not kept.
  std::filesystem::path state_dir;
  double save_period_s = 60;      // learned tables saved this often while running; 0 = at stop only
  double telemetry_rate_hz = 50;  // CSV rows per second (at most the 50 Hz task's rate)
  control::ControlSettings control;
};

DaemonSettings parse_daemon_settings(const settings::Document& document);

// The `supervisor` section: the keys, ranges and defaults SupervisorSettings declares.
core::SupervisorSettings parse_supervisor(const settings::Document& document);

std::unique_ptr<motion::Trajectory> parse_motion(const settings::Document& document,
                                                 std::span<const hal::JointInfo> joints);

struct StageSpec {
  std::string plugin;
  const jointd_controller_descriptor* descriptor = nullptr;
  std::vector<double> params;  // declaration order
};

struct JointSpec {
  std::vector<StageSpec> stack;  // trajectory-rate stages first, then at most one joint-rate stage
  double position_gain = 0;      // 1/s: v_sp = v_des + gain * (q_des + correction - q_meas)
};

// Finds a controller plugin by name (loading it on first use); throws loader::PluginLoadError.
using PluginResolver = std::function<const jointd_controller_descriptor&(std::string_view name)>;

std::vector<JointSpec> parse_joints(const settings::Document& document,
                                    std::span<const hal::JointInfo> joints,
                                    const PluginResolver& resolve);

// The named groups of `joints.groups`, as joint indices.
std::map<std::string, std::vector<std::size_t>, std::less<>> parse_joint_groups(
    const settings::Document& document, std::span<const hal::JointInfo> joints);

// Index of `name` in `joints`, or a ConfigError at `where` naming the known joints.
std::size_t joint_index(std::span<const hal::JointInfo> joints, const settings::ConfigReader& where,
                        const std::string& name);

}  // namespace jointd::config
