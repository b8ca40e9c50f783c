// The daemon from config file to report: validate everything, load plugins, build the joint
// stacks (assemble, here), then run them: the phases of app::Daemon (daemon.hpp).
#pragma once

#include <jointd/hal/backend.hpp>

#include <cstdint>
#include <filesystem>
#include <memory>
#include <optional>
#include <vector>

#include <jointd/settings/document.hpp>
#include "config/daemon_config.hpp"
#include "core/control_loop.hpp"
#include "motion/motion.hpp"

namespace jointd::app {

struct RunOptions {
  std::filesystem::path config;
  bool lockstep = false;                // the sim runs as fast as it can instead of in real time
  double duration_s = 0;                // 0 = until SIGTERM/SIGINT
  std::filesystem::path report;         // JSON report; empty = none
  std::filesystem::path telemetry_csv;  // empty = none
  std::filesystem::path record;         // MCAP recording of the live view's channels; empty = none
  std::vector<std::filesystem::path> plugin_dirs;
  bool check_only = false;  // validate the config and plugins, then exit
  std::size_t steady_cycles = 3;
};

enum ExitCode : int { kExitOk = 0, kExitRuntimeError = 1, kExitConfigError = 2 };

// The folders searched for plugins by name after the config's and the command line's: next to
// the executable in the build tree, and the install prefix's lib/jointd/plugins.
std::vector<std::filesystem::path> default_plugin_dirs();

// Everything a run is made of, validated and configured, before anything moves.
struct Assembly {
  std::unique_ptr<settings::Document> document;
  config::DaemonSettings settings;
  core::SupervisorSettings supervisor;
  core::BalanceGuardSettings balance_guard;
  core::StabiliserSettings stabiliser;
  core::StreamSettings stream;  // `setpoints`, with motion.limits' velocities
  config::MotionStart motion_start = config::MotionStart::kAuto;  // motion.start, for the backend
  std::shared_ptr<const void> plugins;  // keeps the plugin libraries mapped; outlives `stacks`
  std::unique_ptr<hal::Backend> backend;
  std::unique_ptr<motion::Trajectory> trajectory;
  std::vector<std::uint64_t> motion_hashes;  // one per motion of `trajectory`: whose tables
  std::vector<core::JointStack> stacks;
  // The balance estimate, when `balance.urdf` is set and the backend has foot sensors.
  std::unique_ptr<balance::BalanceEstimator> balance;
};

// The balance estimate of `backend`'s feet, their cells placed through the chains of
// `settings.urdf` from the measured joint angles; none without a URDF or feet. Throws
// kinematics::ModelError.
std::unique_ptr<balance::BalanceEstimator> balance_estimator(
    const balance::BalanceSettings& settings, const hal::Backend& backend);

// Loads and validates the config, configures the backend, loads the plugins and configures a
// controller instance per joint and stage. Throws settings::ConfigError (located) or
// loader::PluginLoadError.
Assembly assemble(const RunOptions& options, const hal::Registry& backends);

// The control loop's options as jointd runs `assembly` for `run`: the config's supervisor,
// balance guard, stabiliser, streaming, stage timing and telemetry rate, the run's duration.
core::ControlLoop::Options loop_options(const Assembly& assembly, const RunOptions& run);

// The control loop of `assembly` over `backend` (the assembly's, or a test's tap in front of it),
// the joint stacks, trajectory and balance estimate moved into it, prepared: the one assembly of
// the loop, for jointd and the tests' daemons alike.
std::unique_ptr<core::ControlLoop> build_loop(Assembly& assembly,
                                              const core::ControlLoop::Options& options,
                                              hal::Backend& backend);

// A whole run (Daemon::run): the process's exit code.
int run_daemon(const RunOptions& options, const hal::Registry& backends);

}  // namespace jointd::app
