#include "app/daemon.hpp"

#include <fmt/format.h>
#include <spdlog/spdlog.h>
#include <jointd/persist/atomic_file.hpp>
#include <jointd/settings/config_reader.hpp>
#include <jointd/settings/document.hpp>
#include <jointd/settings/fields.hpp>

#include <unistd.h>

#include <algorithm>
#include <csignal>
#include <cstdio>
#include <ctime>
#include <fstream>
#include <span>
#include <string>

#include "app/loop_log.hpp"
#include "app/output_paths.hpp"
#include "app/real_time_policy.hpp"

#include "config/daemon_config.hpp"
#include "live/channels.hpp"
#include "live/log_sink.hpp"
#include "loader/plugin_loader.hpp"
#include "service/service_support.hpp"

namespace jointd::app {

namespace {

// How often the main thread may warn about overruns or dropped telemetry.
constexpr std::chrono::seconds kWarningInterval{5};
// How long the main thread waits for a stop signal between two drains.
constexpr timespec kServeInterval{0, 20'000'000};
// In the state directory while jointd runs: found at a start, the last run did not stop in order.
constexpr const char* kRunningMarker = "jointd.running";
constexpr const char* kHowToStart = "`jointctl arm`, then `jointctl motion start`";

sigset_t stop_signals() {
  sigset_t set;
  sigemptyset(&set);
  sigaddset(&set, SIGTERM);
  sigaddset(&set, SIGINT);
  return set;
}

}  // namespace

Daemon::Daemon(const RunOptions& options, const hal::Registry& backends)
    : options_(options), backends_(backends), signals_(stop_signals()) {}

int Daemon::run() {
  pthread_sigmask(SIG_BLOCK, &signals_, nullptr);
  if (const auto exit = assemble()) return *exit;
  if (const auto exit = check_output_paths()) return *exit;
  fatal_signals_.emplace(*assembly_.backend);
  try {
    return run_assembled();
  } catch (const std::exception& e) {
    return abandon(e);
  }
}

int Daemon::run_assembled() {
  if (const auto exit = open_control_socket()) return *exit;
  if (const auto exit = open_live_view()) return *exit;
  if (const auto exit = open_recording()) return *exit;
  install_log_sink();
  if (const auto exit = arm()) return *exit;
  if (const auto exit = prepare_loop()) return *exit;
  start_loop();
  serve();
  stop();
  disarm();
  save_tables();
  shut_down();
  return write_report();
}

std::optional<int> Daemon::assemble() {
  try {
    assembly_ = app::assemble(options_, backends_);
  } catch (const settings::ConfigError& e) {
    spdlog::error("{}", e.what());
    return kExitConfigError;
  } catch (const loader::PluginLoadError& e) {
    spdlog::error("{}", e.what());
    return kExitConfigError;
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", options_.config.string(), e.what());
    return kExitConfigError;
  }
  if (options_.check_only) {
    spdlog::info("{}: configuration valid ({} joints)", options_.config.string(),
                 assembly_.stacks.size());
    return kExitOk;
  }
  return std::nullopt;
}

std::optional<int> Daemon::check_output_paths() {
  // Each with what named it: the option, or the config's key where it was set.
  std::vector<std::pair<std::string, std::optional<std::string>>> checks;
  if (!options_.report.empty()) checks.emplace_back("--report", unwritable_file(options_.report));
  if (!options_.telemetry_csv.empty()) {
    checks.emplace_back("--telemetry", unwritable_file(options_.telemetry_csv));
  }
  if (!options_.record.empty()) checks.emplace_back("--record", unwritable_file(options_.record));
  if (!daemon_settings().state_dir.empty()) {
    const settings::ConfigReader key =
        settings::ConfigReader(assembly_.document->section("daemon"), "daemon")["state_dir"];
    checks.emplace_back(
        key.defined() ? key.where() + ": daemon.state_dir" : "$STATE_DIRECTORY (daemon.state_dir)",
        unwritable_directory(daemon_settings().state_dir));
  }
  bool refused = false;
  for (const auto& [named_by, why] : checks) {
    if (!why) continue;
    spdlog::error("{}: cannot write {}; nothing moved", named_by, *why);
    refused = true;
  }
  return refused ? std::optional<int>(kExitRuntimeError) : std::nullopt;
}

// An exception no phase expected: the loop ramps down and the drives disarm as at a stop, and the
// exit says why, rather than std::terminate's abort.
int Daemon::abandon(const std::exception& error) {
  spdlog::error("the run ends here: {}", error.what());
  if (rt_thread_) {
    loop_->request_stop();
    rt_thread_->join();
  } else {
    remove_running_marker();  // the loop never ran: nothing moved
  }
  disarm();
  return kExitRuntimeError;
}

std::optional<int> Daemon::open_control_socket() {
  if (daemon_settings().control.socket.empty()) return std::nullopt;
  try {
    server_ = std::make_unique<control::ControlServer>(daemon_settings().control, dispatcher_);
  } catch (const std::exception& e) {
    spdlog::error("{}", e.what());
    return kExitRuntimeError;
  }
  std::signal(SIGPIPE, SIG_IGN);  // a client that hung up is an error code, not a signal
  return std::nullopt;
}

std::optional<int> Daemon::arm() {
  const bool hardware = assembly_.backend->drives_hardware();
  if (daemon_settings().lock_memory && !accept_setup(rt::lock_memory(), hardware)) {
    return kExitRuntimeError;
  }
  if (hardware && !options_.lockstep && !accept_setup(probe_scheduler(rt_thread_config()), true)) {
    return kExitRuntimeError;
  }
  const std::filesystem::path marker = running_marker();
  std::error_code error;
  const bool unclean = !marker.empty() && std::filesystem::exists(marker, error);
  const bool waits_for_operator =
      unclean || assembly_.motion_start == config::MotionStart::kOnRequest;
  if (unclean) {
    spdlog::warn(
        "{} exists: the last run did not stop in order (a crash, a kill, a power cut), so the "
        "drives stay disarmed and the motion waits for an operator: {}",
        marker.string(), kHowToStart);
  } else if (waits_for_operator) {
    spdlog::info("motion.start on_request: the drives stay disarmed, the motion waits: {}",
                 kHowToStart);
  }
  if (!waits_for_operator) {
    std::string why_not;
    if (!hal::arm_now(*assembly_.backend, why_not)) {
      spdlog::error("cannot arm the {} backend: {}", "HAL", why_not);
      return kExitRuntimeError;
    }
  }
  write_running_marker();
  return std::nullopt;
}

std::filesystem::path Daemon::running_marker() const {
  const std::filesystem::path& dir = daemon_settings().state_dir;
  return dir.empty() ? dir : dir / kRunningMarker;
}

void Daemon::write_running_marker() const {
  const std::filesystem::path marker = running_marker();
  if (marker.empty()) return;
  try {
    std::filesystem::create_directories(marker.parent_path());
    const std::string text = fmt::format("{}\n", ::getpid());
    persist::write_file_atomically(marker, std::as_bytes(std::span(text)));
  } catch (const std::exception& e) {
    spdlog::warn("cannot write {}: {}; a start after a crash will not know it", marker.string(),
                 e.what());
  }
}

std::optional<int> Daemon::prepare_loop() {
  hal::Backend& backend = *assembly_.backend;
  loop_ = build_loop(assembly_, loop_options(assembly_, options_), backend);
  learners_.emplace(*loop_);
  tables_.emplace(*learners_, daemon_settings().state_dir, std::move(assembly_.motion_hashes));
  try {
    tables_->warm_start();
  } catch (const tables::TableFileError& e) {
    spdlog::error("{}", e.what());
    loop_->shut_down();
    hal::disarm_now(*assembly_.backend);
    remove_running_marker();  // stopped in order: nothing moved
    return kExitRuntimeError;
  }

  const auto period = std::chrono::nanoseconds(std::llround(backend.period() * 1e9));
  if (options_.lockstep) {
    clock_ = std::make_unique<rt::LockstepClock>(period, [] {});
  } else {
    clock_ = std::make_unique<rt::PeriodicClock>(period);
  }
  if (!options_.telemetry_csv.empty()) {
    csv_.emplace(options_.telemetry_csv, loop_->joints(), backend.feet(),
                 loop_->balance_estimated());
  }
  report_.emplace(loop_->joints(), options_.steady_cycles);
  for (const core::JointStack& joint : loop_->joints()) joint_names_.push_back(joint.info.name);
  feet_.assign(backend.feet().begin(), backend.feet().end());
  return std::nullopt;
}

rt::RtThreadConfig Daemon::rt_thread_config() const {
  rt::RtThreadConfig thread_config;
  thread_config.name = "jointd-rt";
  // In lockstep the loop never sleeps: at SCHED_FIFO it would starve the main thread that drains
  // its rings (on 2 cores, with a compiler beside it). Lockstep needs no deadline, so it runs at
  // normal priority; real time gets the configured one.
  thread_config.priority = options_.lockstep ? 0 : daemon_settings().rt_priority;
  thread_config.cpus = daemon_settings().cpus;
  thread_config.signal_stack = signal_stack_bytes();  // a stack overflow still disarms
  return thread_config;
}

void Daemon::start_loop() {
  wall_start_ = Clock::now();
  learners_->mark_running();
  rt_thread_.emplace(rt_thread_config(),
                     [this](const std::stop_token& stop) { loop_->run(*clock_, stop); });
  for (const std::string& warning : rt_thread_->report().warnings()) {
    spdlog::warn("{}; running on without it", warning);
  }

  service_.emplace(*loop_, *clock_, *tables_,
                   config::parse_joint_groups(*assembly_.document, assembly_.backend->joints()));
  service_->add_methods(dispatcher_);
  // Before either server's thread starts: both call the dispatcher.
  const live::FoxgloveSettings& foxglove = daemon_settings().foxglove;
  if (live_ && foxglove.parameters_readable()) {
    foxglove_parameters_.emplace(dispatcher_, foxglove.parameters_writable()
                                                  ? control::Access::kOperator
                                                  : control::Access::kReadOnly);
    live_->serve_parameters(*foxglove_parameters_);
    // Every change, from the socket or from Foxglove, to Foxglove's parameter subscribers.
    service_->on_param_change([live = live_.get()](const control::Json& changes) {
      live->parameters_changed(FoxgloveParameters::foxglove_parameters(changes));
    });
  }
  if (server_) {
    service_->add_stats_section("control", [this] { return server_->stats(); });
    server_->start();
    spdlog::info("control socket {}", daemon_settings().control.socket.string());
  }

  if (live_) {
    live_start_ns_ = live::unix_now_ns();
    service_->add_stats_section("foxglove", [this] { return live_->stats(); });
    live_->start();
    spdlog::info("Foxglove live view on ws://{}", daemon_settings().foxglove.listen);
  }

  systemd_.emplace();
  systemd_->ready(fmt::format("running {} joints, {}", loop_->joints().size(),
                              options_.lockstep ? "lockstep" : "real time"));
  if (systemd_->watchdog_enabled()) {
    watchdog_.emplace(systemd_->watchdog_interval(), [this] { return loop_->counters().ticks; });
  }
  if (tables_->kept() && daemon_settings().save_period_s > 0) {
    saver_.emplace(*tables_, std::chrono::duration<double>(daemon_settings().save_period_s),
                   service::kRtTimeout);
  }
}

void Daemon::serve() {
  // The RT thread only counts overruns and dropped telemetry; they are reported from here, at
  // most every kWarningInterval, so a struggling loop cannot flood the log. Saves and the
  // watchdog's pings have threads of their own (start_loop).
  const auto start = Clock::now();
  Warnings warnings{rt::RateLimitedCounter(kWarningInterval, start),
                    rt::RateLimitedCounter(kWarningInterval, start),
                    core::StageBudgetWarnings(loop_->stage_timing(), kWarningInterval, start)};
  while (!loop_->finished()) {
    take_stop_signal();
    drain();
    warn(warnings, Clock::now());
    publish_health(Clock::now());
  }
}

void Daemon::take_stop_signal() {
  const int signal = sigtimedwait(&signals_, nullptr, &kServeInterval);
  if (signal == SIGTERM || signal == SIGINT) {
    spdlog::info("signal {}: stopping (commands ramp to zero)", signal);
    systemd_->stopping();
    loop_->request_stop();
  }
}

void Daemon::drain() {
  if (service_) {
    for (const std::string& line : service_->stream_events()) spdlog::warn("{}", line);
  }
  loop_->joint_fault_events().drain(
      [&](const core::JointFaultEvent& event) { log_joint_fault(event, loop_->joints()); });
  const bool joints_wanted = wanted(live::kJoints);
  const bool transforms_wanted = robot_poses_ && wanted(live::kTransforms);
  const bool balance_wanted = balance_scene_ && wanted(live::kBalance);
  loop_->telemetry().drain([&](const core::TelemetryRow& row) {
    if (csv_) csv_->write(row);
    if (joints_wanted)
      publish(live::kJoints, row.time, live::joints_message(row, joint_names_, feet_));
    if (transforms_wanted) publish_transforms(row);
    if (balance_wanted) publish_balance(row);
  });
  loop_->cycles().drain([&](const core::CycleRecord& record) {
    report_->add(record);
    log_cycle(record, loop_->joints());
    systemd_->status(fmt::format("cycle {} done", record.cycle));
    if (server_) server_->publish("cycles", service_->cycle_notification(record));
    walked_.add(record.gait);
    if (wanted(live::kCycles)) {
      publish(live::kCycles, record.end_time,
              live::cycle_message(record, joint_names_, walked_.total()));
    }
  });
  const bool supervisor_wanted = wanted(live::kSupervisor);
  loop_->supervisor().events().drain([&](const core::SupervisorEvent& event) {
    log_supervisor_event(event, joint_names_);
    if (supervisor_wanted) {
      publish(live::kSupervisor, event.time, live::supervisor_message(event, joint_names_));
    }
  });
  record_log_lines();
}

// Log lines come from any thread with the wall clock's time; in the file they take the loop's time
// at the drain that writes them, which never goes back (and leaves the rest of a lockstep
// recording as it is). Their own time stays in the message's `timestamp`.
void Daemon::warn(Warnings& warnings, Clock::time_point now) const {
  const rt::ClockCounters clock_counts = clock_->counters();
  if (const auto report = warnings.overruns.poll(clock_counts.overruns, now)) {
    spdlog::warn("{} overruns in the last {:.1f} s ({} in all, {} periods skipped)",
                 report->increase, std::chrono::duration<double>(report->window).count(),
                 report->total, clock_counts.missed_periods);
  }
  if (const auto report = warnings.dropped_rows.poll(loop_->counters().telemetry_dropped, now)) {
    spdlog::warn("{} telemetry rows dropped in the last {:.1f} s: the writer falls behind",
                 report->increase, std::chrono::duration<double>(report->window).count());
  }
  if (const std::optional<std::string> line = warnings.stage_budgets.poll(now)) {
    spdlog::warn("stages {}", *line);
  }
}

void Daemon::stop() {
  rt_thread_->join();
  // The loop no longer ticks: systemd's watchdog stops applying before the last save.
  systemd_->stopping();
  watchdog_.reset();
  // Not joined here: a save stuck on a slow disk must not hold up what the stop does next.
  if (saver_) saver_->request_stop();
  wall_end_ = Clock::now();
  drain();
  // The run's last counters, also in a run too short for the serve loop's health messages.
  next_health_ = {};
  publish_health(Clock::now());
  if (server_) server_->stop();
  if (live_) live_->stop();
  close_recording();
}

void Daemon::disarm() {
  hal::disarm_now(*assembly_.backend);
  spdlog::info("drives disarmed");
}

void Daemon::save_tables() {
  saver_.reset();  // a periodic save in progress finishes first
  if (!tables_->kept() || rt_failed()) return;
  const std::size_t saved = tables_->save_all(service::kRtTimeout);
  spdlog::info("saved {} of {} learned tables ({} motion(s)) in {}", saved,
               learners_->learners().size() * tables_->motion_count(), tables_->motion_count(),
               tables_->state_dir().string());
}

void Daemon::shut_down() {
  if (live_log_sink_) {
    auto& sinks = spdlog::default_logger()->sinks();
    sinks.erase(std::remove(sinks.begin(), sinks.end(), live_log_sink_), sinks.end());
    live_log_sink_.reset();
  }
  if (csv_) csv_->flush();
  loop_->shut_down();
  if (rt_failed()) {
    spdlog::error("RT thread failed: {}", rt_thread_->failure());
    return;  // the marker stays: the next start waits for an operator
  }
  remove_running_marker();
}

void Daemon::remove_running_marker() const {
  std::error_code error;
  if (const std::filesystem::path marker = running_marker(); !marker.empty()) {
    std::filesystem::remove(marker, error);
  }
}

int Daemon::write_report() {
  RunReport::Timing timing;
  timing.simulated_s = loop_->time();
  timing.wall_s = std::chrono::duration<double>(wall_end_ - wall_start_).count();
  timing.lockstep = options_.lockstep;
  timing.clock = clock_->counters();
  timing.latency = clock_->latency().snapshot().summary();
  timing.loop = loop_->counters();
  timing.stabiliser = loop_->stabiliser_counters();
  timing.backend = service::backend_counters_json(loop_->backend());
  timing.stage_timing = service::stage_timing_json(loop_->stage_timing());
  if (live_) timing.foxglove = live_->stats();
  SupervisorOutcome supervisor{
      loop_->supervisor().counters(), loop_->balance_guard_counters(), {}, {}};
  for (std::size_t j = 0; j < loop_->joints().size(); ++j) {
    if (loop_->supervisor().frozen(j)) {
      supervisor.frozen_joints.push_back(loop_->joints()[j].info.name);
    }
  }
  supervisor.delay_estimates = service::delay_estimates_json(loop_->supervisor(), loop_->joints());
  if (!options_.report.empty()) {
    std::ofstream out(options_.report);
    out << report_->to_json(timing, supervisor, options_.config.string());
    if (!out) {
      spdlog::error("cannot write the report to {}", options_.report.string());
      return kExitRuntimeError;
    }
  }
  std::fputs(report_->table(loop_->trajectory().names()).c_str(), stdout);
  spdlog::info("{:.1f} s simulated in {:.1f} s wall ({:.1f}x real time), {} overruns",
               timing.simulated_s, timing.wall_s,
               timing.wall_s > 0 ? timing.simulated_s / timing.wall_s : 0.0, timing.clock.overruns);
  return rt_failed() || recording_failed_ ? kExitRuntimeError : kExitOk;
}

int run_daemon(const RunOptions& options, const hal::Registry& backends) {
  return Daemon(options, backends).run();
}

}  // namespace jointd::app
