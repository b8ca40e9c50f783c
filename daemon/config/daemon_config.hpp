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
#include <jointd/settings/fields.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <vector>

#include <jointd/settings/document.hpp>
#include "balance/balance_estimator.hpp"
#include "config/motion_file.hpp"
#include "control/control_settings.hpp"
#include "core/balance_guard.hpp"
#include "core/gait_stabiliser.hpp"
#include "core/learning_supervisor.hpp"
#include "core/stage_timing.hpp"
#include "core/streamed_setpoints.hpp"
#include "live/live_settings.hpp"
#include "motion/motion.hpp"

namespace jointd::config {

// A key of a section read by hand (a list, an account, a subsection) rather than declared as a
// field: allowed beside the declared fields and shown with them in the reference.
struct DaemonSettings {
  std::vector<std::filesystem::path> plugin_dirs;  // searched before the built-in folders
  int rt_priority = 0;
  std::vector<int> cpus;  // affinity of the RT thread
  bool lock_memory = true;
  std::filesystem::path state_dir;
  double save_period_s = 60;
  double telemetry_rate_hz = 50;  // capped by the backend's trajectory rate: check_telemetry_rate
  control::ControlSettings control;
  live::FoxgloveSettings foxglove;
  core::StageTimingSettings stage_timing;

  static constexpr auto fields() {
    using S = DaemonSettings;
    return std::tuple{
        settings::number("rt_priority", &S::rt_priority, 0, 99, "",
                         "SCHED_FIFO priority of the control thread; 0 = normal scheduling"),
        settings::flag("lock_memory", &S::lock_memory, "mlockall before the RT thread starts"),
        settings::text("state_dir", &S::state_dir,
                       "learned tables are kept here; default $STATE_DIRECTORY (systemd's "
                       "StateDirectory=), else not kept"),
        settings::number("save_period_s", &S::save_period_s, 0, 86400, "s",
                         "learned tables saved this often while running; 0 = at stop only"),
        settings::number("telemetry_rate_hz", &S::telemetry_rate_hz, 0,
                         std::numeric_limits<double>::infinity(), "Hz",
                         "telemetry CSV rows per second, at most the trajectory rate (5 joint "
                         "periods: 50 Hz on GuRoo); 0 = none"),
    };
  }
};

inline constexpr std::array kDaemonExtraKeys{
    settings::ExtraKey{"plugin_dirs", "list of paths", "[]",
                       "controller plugins are searched here before the build tree and the install "
                       "prefix"},
    settings::ExtraKey{"cpus", "list of CPU numbers 0..1023", "[] (any)",
                       "affinity of the control thread"},
    settings::ExtraKey{"control", "map", "", "the control socket: `daemon.control` below"},
    settings::ExtraKey{"foxglove", "map", "", "the live view: `daemon.foxglove` below"},
    settings::ExtraKey{"stage_timing", "map", "",
                       "the timing of the loop's stages and their budgets: `daemon.stage_timing` "
                       "below"},
};

inline constexpr std::array kControlExtraKeys{
    settings::ExtraKey{"group", "group name or number", "the daemon's group",
                       "group of the socket file (mode 0660)"},
    settings::ExtraKey{"allow_uids", "list of user names or numbers", "[]",
                       "users that may connect besides root and the daemon's own"},
    settings::ExtraKey{"allow_gids", "list of group names or numbers", "[group]",
                       "a peer with one of these groups (primary or supplementary) may connect"},
    settings::ExtraKey{"operator_group", "group name or number", "none",
                       "its members (primary or supplementary) are operators, like root and "
                       "jointd's own user: they may change things; other peers may only read"},
};

// How a run's motion starts (`motion.start`).
enum class MotionStart : std::uint8_t {
  kAuto,       // the drives arm and the motion starts with the run
  kOnRequest,  // the drives come up disarmed; an operator arms them, then starts the motion
};

// The `motion` section's declared settings; the library of motions is read by hand
// (parse_motions).
struct MotionSettings {
  std::string run;  // the motion started with the run, and by `motion.start` without a name
  double settle_s = 2;
  std::string start;  // "auto" or "on_request"; empty: by the backend (start_for)

  static constexpr auto fields() {
    using S = MotionSettings;
    return std::tuple{
        settings::text("run", &S::run,
                       "the motion of `motions` the run starts with, and `motion.start` without "
                       "a name; unset: the only one"),
        settings::number("settle_s", &S::settle_s, 0.02, 600, "s",
                         "the blend from the posture a motion starts at to its rest posture, and "
                         "from one motion's cycle into the next motion"),
        settings::text(
            "start", &S::start,
            "`auto`: the drives arm and the motion starts with the run; `on_request`: jointd "
            "comes up with the drives disarmed and waits for `jointctl arm`, then `jointctl "
            "motion start`. Unset: on_request on a backend that drives hardware (socketcan), "
            "auto in simulation. After an unclean stop every start waits")};
  }

  // What `start` means on a backend that does or does not drive real hardware.
  MotionStart start_for(bool drives_hardware) const noexcept {
    if (start.empty()) return drives_hardware ? MotionStart::kOnRequest : MotionStart::kAuto;
    return start == "auto" ? MotionStart::kAuto : MotionStart::kOnRequest;
  }
};

inline constexpr std::array kMotionExtraKeys{
    settings::ExtraKey{"motions", "map name: `motion.motions.<name>`", "",
                       "the library of motions, each a motion file (docs/motions.md)"},
    settings::ExtraKey{"limits", "map: `defaults`, joint names", "",
                       "each joint's velocity and acceleration limits, `motion.limits.<joint>`"},
};

// One motion of the library.
struct MotionEntry {
  std::filesystem::path file;  // relative to the config file that names it
  double period_s = 0;

  static constexpr auto fields() {
    using S = MotionEntry;
    return std::tuple{
        settings::text("file", &S::file, "the motion file (docs/motions.md)"),
        settings::number("period_s", &S::period_s, 0, 600, "s",
                         "replaces the file's period; 0 = the file's"),
    };
  }
};

// The motions the config names, loaded and validated, and the one the run starts with.
struct MotionLibrary {
  std::vector<std::string> names;
  std::vector<LoadedMotion> motions;
  std::size_t run = 0;
  double settle_s = 2;
  std::vector<MotionLimits> limits;  // per joint: motion.limits
};

// The `motion` section's declared settings, `start` one of its choices (file:line otherwise).
MotionSettings parse_motion_settings(const settings::Document& document);

DaemonSettings parse_daemon_settings(const settings::Document& document);

// Refuses a `daemon.telemetry_rate_hz` set above the trajectory rate, 1 / `trajectory_period_s`
// (a row at most every trajectory tick), at the line that set it.
void check_telemetry_rate(const settings::Document& document, const DaemonSettings& settings,
                          double trajectory_period_s);

// Trajectory ticks per telemetry row at `telemetry_rate_hz` (at least 1); 0 = no rows.
std::uint32_t telemetry_every(double telemetry_rate_hz, double trajectory_period_s);

// The `supervisor` section: the keys, ranges and defaults SupervisorSettings declares.
core::SupervisorSettings parse_supervisor(const settings::Document& document);

// The `balance` section: the keys, ranges and defaults BalanceSettings declares; the URDF must be
// readable.
balance::BalanceSettings parse_balance(const settings::Document& document);
// `balance.guard`: the learning supervisor's balance guard, as BalanceGuardSettings declares.
core::BalanceGuardSettings parse_balance_guard(const settings::Document& document);
// `balance.stabiliser`: the gait's stabiliser, as StabiliserSettings declares.
core::StabiliserSettings parse_stabiliser(const settings::Document& document);
// The `setpoints` section (streamed set-points, docs/motions.md), each joint's velocity limit
// from `limits` (motion.limits).
core::StreamSettings parse_stream_settings(const settings::Document& document,
                                           std::span<const MotionLimits> limits);

// Each motion file of `motion.motions` loaded (file:line errors in the motion file), checked
// against the joints' ranges and `motion.limits`.
MotionLibrary parse_motions(const settings::Document& document,
                            std::span<const hal::JointInfo> joints);

struct StageSpec {
  std::string plugin;
  const jointd_controller_descriptor* descriptor = nullptr;
  std::vector<double> params;  // declaration order
};

// A joint's settings, layer by layer (`joints.defaults`, then `joints.settings.<group or joint>`
// in file order): the declared fields, its `stack` and each controller's parameters.
struct JointSpec {
  std::vector<StageSpec> stack;  // trajectory-rate stages first, then at most one joint-rate stage
  double position_gain = 0;

  static constexpr auto fields() {
    using S = JointSpec;
    return std::tuple{
        settings::number("position_gain", &S::position_gain, 0, 1000, "1/s",
                         "the velocity loop's set-point is v_des + position_gain · (q_des + "
                         "correction - q_meas)"),
    };
  }
};

inline constexpr std::array kJointsExtraKeys{
    settings::ExtraKey{"defaults", "map", "", "every joint's settings, first: `joints.<layer>`"},
    settings::ExtraKey{"groups", "map name: list of joints", "",
                       "named groups of joints (not named like a joint)"},
    settings::ExtraKey{"settings", "map group or joint: settings", "",
                       "then each group's or joint's settings in file order, each overriding what "
                       "came before: `joints.<layer>`"},
};

inline constexpr std::array kJointLayerExtraKeys{
    settings::ExtraKey{"stack", "list of controller plugins", "required for a DC motor",
                       "the joint's controllers in order, the 250 Hz velocity loop (e.g. `pi`) "
                       "last; each at most once"},
    settings::ExtraKey{"<plugin>", "map parameter: value", "the plugin's defaults",
                       "the parameters of a controller of the stack (docs/fam.md, docs/ilc.md, "
                       "plugins/pi/pi_params.cpp)"},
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
