#include "app/daemon_app.hpp"

#include <spdlog/spdlog.h>
#include <unistd.h>
#include <jointd/rt/loop_clock.hpp>
#include <jointd/rt/rate_limited_counter.hpp>
#include <jointd/rt/rt_thread.hpp>
#include <jointd/settings/fields.hpp>

#include <chrono>
#include <csignal>
#include <ctime>
#include <fstream>
#include <map>
#include <memory>
#include <optional>

#include <jointd/settings/document.hpp>
#include "app/run_report.hpp"
#include "app/systemd_notify.hpp"
#include "app/telemetry_csv.hpp"
#include "config/daemon_config.hpp"
#include "control/dispatcher.hpp"
#include "control/server.hpp"
#include "core/control_loop.hpp"
#include "loader/plugin_loader.hpp"
#include "service/daemon_service.hpp"
#include "tables/learned_tables.hpp"

#ifndef JOINTD_INSTALL_PLUGIN_DIR
#define JOINTD_INSTALL_PLUGIN_DIR "/usr/local/lib/jointd/plugins"
#endif

namespace jointd::app {

namespace {

// A table export waits for one RT tick; this bounds a save when the loop is stuck.
constexpr std::chrono::seconds kTableExportTimeout{2};

// Loads each plugin once and keeps it mapped for the life of the run.
class PluginCache {
 public:
  explicit PluginCache(std::vector<std::filesystem::path> dirs) : dirs_(std::move(dirs)) {}
  const jointd_controller_descriptor& get(std::string_view name) {
    auto found = plugins_.find(name);
    if (found == plugins_.end()) {
      found =
          plugins_.emplace(std::string(name), loader::load_controller_plugin_by_name(name, dirs_))
              .first;
      spdlog::debug("loaded controller plugin {} from {}", name, found->second.path().string());
    }
    return found->second.descriptor();
  }

 private:
  std::vector<std::filesystem::path> dirs_;
  std::map<std::string, loader::ControllerPlugin, std::less<>> plugins_;
};

std::vector<core::JointStack> build_stacks(const std::vector<hal::JointInfo>& joints,
                                           std::vector<config::JointSpec> specs,
                                           double joint_period) {
  std::vector<core::JointStack> stacks;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    core::JointStack stack;
    stack.info = joints[j];
    stack.position_gain = specs[j].position_gain;
    for (const config::StageSpec& stage : specs[j].stack) {
      const bool joint_rate = stage.descriptor->rate == JOINTD_RATE_JOINT;
      auto instance = std::make_unique<core::ControllerInstance>(
          *stage.descriptor, joints[j].name,
          joint_rate ? joint_period : joint_period * core::kTrajectoryDivider, stage.params);
      if (joint_rate) {
        stack.velocity_stage = std::move(instance);
      } else {
        stack.trajectory_stages.push_back(std::move(instance));
      }
    }
    stacks.push_back(std::move(stack));
  }
  return stacks;
}

sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  return set;
}

}  // namespace

std::vector<std::filesystem::path> default_plugin_dirs() {
  std::vector<std::filesystem::path> dirs;
  std::error_code ec;
  const auto exe = std::filesystem::read_symlink("/proc/self/exe", ec);
  if (!ec) {
    dirs.push_back(exe.parent_path().parent_path() / "plugins");                     // build tree
    dirs.push_back(exe.parent_path().parent_path() / "lib" / "jointd" / "plugins");  // prefix
  }
  dirs.emplace_back(JOINTD_INSTALL_PLUGIN_DIR);
  return dirs;
}

Assembly assemble(const RunOptions& options, const hal::Registry& backends) {
  Assembly a;
  a.document = settings::Document::load(options.config);
  const settings::Document& document = *a.document;
  settings::ConfigReader(document.section(""), "")
      .allow_only({"daemon", "hal", "motion", "joints", "supervisor"});
  a.settings = config::parse_daemon_settings(document);
  a.supervisor = config::parse_supervisor(document);
  const settings::ConfigReader hal_section(document.section("hal"), "hal");
  if (!hal_section.defined()) hal_section.fail("missing: the hardware backend's section");
  const settings::ConfigReader backend_name = hal_section["backend"];
  try {
    a.backend = backends.create(backend_name.text());
  } catch (const settings::ConfigError& e) {
    backend_name.fail(e.what());
  }
  a.backend->configure(document.section("hal"));
  const std::vector<hal::JointInfo> joints(a.backend->joints().begin(), a.backend->joints().end());

  std::vector<std::filesystem::path> dirs = options.plugin_dirs;
  dirs.insert(dirs.end(), a.settings.plugin_dirs.begin(), a.settings.plugin_dirs.end());
  for (auto& d : default_plugin_dirs()) dirs.push_back(std::move(d));
  auto plugins = std::make_shared<PluginCache>(dirs);
  a.plugins = plugins;
  auto specs = config::parse_joints(
      document, joints, [&plugins](std::string_view name) -> const jointd_controller_descriptor& {
        return plugins->get(name);
      });
  a.trajectory = config::parse_motion(document, joints);
  a.stacks = build_stacks(joints, std::move(specs), a.backend->period());
  return a;
}

int run_daemon(const RunOptions& options, const hal::Registry& backends) {
  // Stop signals are taken synchronously by this thread only; the RT thread never sees them.
  const sigset_t signals = stop_signals();
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  Assembly assembly;
  try {
    assembly = assemble(options, backends);
  } catch (const settings::ConfigError& e) {
    spdlog::error("{}", e.what());
    return kExitConfigError;
  } catch (const loader::PluginLoadError& e) {
    spdlog::error("{}", e.what());
    return kExitConfigError;
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", options.config.string(), e.what());
    return kExitConfigError;
  }
  const config::DaemonSettings& settings = assembly.settings;
  hal::Backend* backend = assembly.backend.get();
  if (options.check_only) {
    spdlog::info("{}: configuration valid ({} joints)", options.config.string(),
                 assembly.stacks.size());
    return kExitOk;
  }

  // The socket is bound before anything moves, so a mistake in its settings stops the start.
  control::Dispatcher dispatcher;
  std::unique_ptr<control::ControlServer> server;
  if (!settings.control.socket.empty()) {
    try {
      server = std::make_unique<control::ControlServer>(settings.control, dispatcher);
    } catch (const std::exception& e) {
      spdlog::error("{}", e.what());
      return kExitRuntimeError;
    }
    std::signal(SIGPIPE, SIG_IGN);  // a client that hung up is an error code, not a signal
  }

  if (settings.lock_memory) {
    const rt::SetupStep locked = rt::lock_memory();
    if (locked.refused()) spdlog::warn("{}", locked.warning());
  }
  std::string why_not;
  if (!backend->arm(why_not)) {
    spdlog::error("cannot arm the {} backend: {}", "HAL", why_not);
    return kExitRuntimeError;
  }

  core::ControlLoop::Options loop_options;
  loop_options.trajectory_divider = core::kTrajectoryDivider;
  loop_options.duration_s = options.duration_s;
  loop_options.supervisor = assembly.supervisor;
  loop_options.telemetry_every =
      settings.telemetry_rate_hz > 0
          ? static_cast<std::uint32_t>(std::max(1.0, 50.0 / settings.telemetry_rate_hz))
          : 0;
  core::ControlLoop loop(*backend, std::move(assembly.stacks), std::move(assembly.trajectory),
                         loop_options);
  loop.prepare();
  tables::LearnerGateway learners(loop);
  tables::LearnedTables tables(learners, settings.state_dir);
  tables.warm_start();

  const auto period = std::chrono::nanoseconds(std::llround(backend->period() * 1e9));
  std::unique_ptr<rt::LoopClock> clock;
  if (options.lockstep) {
    clock = std::make_unique<rt::LockstepClock>(period, [] {});
  } else {
    clock = std::make_unique<rt::PeriodicClock>(period);
  }

  std::optional<TelemetryCsv> csv;
  if (!options.telemetry_csv.empty()) csv.emplace(options.telemetry_csv, loop.joints());
  RunReport report(loop.joints(), options.steady_cycles);

  rt::RtThreadConfig thread_config;
  thread_config.name = "jointd-rt";
  // In lockstep the loop never sleeps: at SCHED_FIFO it would starve the main thread that drains
  // its rings (on 2 cores, with a compiler beside it). Lockstep needs no deadline, so it runs at
  // normal priority; real time gets the configured one.
  thread_config.priority = options.lockstep ? 0 : settings.rt_priority;
  thread_config.cpus = settings.cpus;
  const auto wall_start = std::chrono::steady_clock::now();
  learners.mark_running();
  rt::RtThread rt_thread(thread_config,
                         [&](const std::stop_token& stop) { loop.run(*clock, stop); });
  for (const std::string& warning : rt_thread.report().warnings()) {
    spdlog::warn("{}; running on without it", warning);
  }

  service::DaemonService service(loop, *clock, tables,
                                 config::parse_joint_groups(*assembly.document, backend->joints()));
  service.add_methods(dispatcher);
  if (server) {
    service.set_server_stats([&server] { return server->stats(); });
    server->start();
    spdlog::info("control socket {}", settings.control.socket.string());
  }

  SystemdNotifier systemd;
  systemd.ready(fmt::format("running {} joints, {}", loop.joints().size(),
                            options.lockstep ? "lockstep" : "real time"));
  std::uint64_t last_ticks = 0;
  auto drain = [&] {
    loop.telemetry().drain([&](const core::TelemetryRow& row) {
      if (csv) csv->write(row);
    });
    loop.cycles().drain([&](const core::CycleRecord& record) {
      report.add(record);
      std::string line;
      for (std::size_t j = 0; j < loop.joints().size(); ++j) {
        if (loop.joints()[j].trajectory_stages.empty()) continue;
        line +=
            fmt::format(" {} {:.3f}", loop.joints()[j].info.name, settings::degrees(record.rms[j]));
      }
      spdlog::info("cycle {} done at {:.1f} s; learning joints' RMS [deg]:{}", record.cycle,
                   record.end_time, line.empty() ? " none" : line);
      systemd.status(fmt::format("cycle {} done", record.cycle));
      if (server) server->publish("cycles", service.cycle_notification(record));
    });
  };
  const bool save_periodically = tables.kept() && settings.save_period_s > 0;
  const auto save_period = std::chrono::duration<double>(settings.save_period_s);
  auto last_save = std::chrono::steady_clock::now();
  // The RT thread only counts overruns and dropped telemetry; they are reported from here, at
  // most every 5 s, so a struggling loop cannot flood the log.
  rt::RateLimitedCounter overruns(std::chrono::seconds(5), last_save);
  rt::RateLimitedCounter dropped_rows(std::chrono::seconds(5), last_save);
  while (!loop.finished()) {
    const timespec wait{0, 20'000'000};
    const int signal = sigtimedwait(&signals, nullptr, &wait);
    if (signal == SIGTERM || signal == SIGINT) {
      spdlog::info("signal {}: stopping (commands ramp to zero)", signal);
      systemd.stopping();
      loop.request_stop();
    }
    drain();
    const auto now = std::chrono::steady_clock::now();
    const rt::ClockCounters clock_counts = clock->counters();
    if (const auto report = overruns.poll(clock_counts.overruns, now)) {
      spdlog::warn("{} overruns in the last {:.1f} s ({} in all, {} periods skipped)",
                   report->increase, std::chrono::duration<double>(report->window).count(),
                   report->total, clock_counts.missed_periods);
    }
    if (const auto report = dropped_rows.poll(loop.counters().telemetry_dropped, now)) {
      spdlog::warn("{} telemetry rows dropped in the last {:.1f} s: the writer falls behind",
                   report->increase, std::chrono::duration<double>(report->window).count());
    }
    const std::uint64_t ticks = loop.counters().ticks;
    systemd.keep_alive(ticks != last_ticks);
    last_ticks = ticks;
    if (save_periodically && std::chrono::steady_clock::now() - last_save >= save_period) {
      tables.save_all(kTableExportTimeout);
      last_save = std::chrono::steady_clock::now();
    }
  }
  rt_thread.join();
  const auto wall_end = std::chrono::steady_clock::now();
  drain();
  if (server) server->stop();
  if (tables.kept() && rt_thread.failure().empty()) {
    const std::size_t saved = tables.save_all(kTableExportTimeout);
    spdlog::info("saved {} of {} learned tables in {}", saved, learners.learners().size(),
                 tables.state_dir().string());
  }
  if (csv) csv->flush();
  loop.shut_down();
  backend->disarm();
  if (!rt_thread.failure().empty()) spdlog::error("RT thread failed: {}", rt_thread.failure());

  RunReport::Timing timing;
  timing.simulated_s = loop.time();
  timing.wall_s = std::chrono::duration<double>(wall_end - wall_start).count();
  timing.lockstep = options.lockstep;
  timing.clock = clock->counters();
  timing.latency = clock->latency().snapshot().summary();
  timing.loop = loop.counters();
  SupervisorOutcome supervisor{loop.supervisor().counters(), {}};
  for (std::size_t j = 0; j < loop.joints().size(); ++j) {
    if (loop.supervisor().frozen(j)) supervisor.frozen_joints.push_back(loop.joints()[j].info.name);
  }
  if (!options.report.empty()) {
    std::ofstream out(options.report);
    out << report.to_json(timing, supervisor, options.config.string());
    if (!out) {
      spdlog::error("cannot write the report to {}", options.report.string());
      return kExitRuntimeError;
    }
  }
  std::fputs(report.table().c_str(), stdout);
  spdlog::info("{:.1f} s simulated in {:.1f} s wall ({:.1f}x real time), {} overruns",
               timing.simulated_s, timing.wall_s,
               timing.wall_s > 0 ? timing.simulated_s / timing.wall_s : 0.0, timing.clock.overruns);
  return rt_thread.failure().empty() ? kExitOk : kExitRuntimeError;
}

}  // namespace jointd::app
