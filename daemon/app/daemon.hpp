// One run of the daemon as its phases, in the order run() calls them:
//
//   assemble          config, plugins, backend, joint stacks (exit 2 on a mistake; --check ends)
//   open the socket   bound before anything moves, so a mistake in its settings stops the start
//   open the live view  the Foxglove server bound (daemon.foxglove.listen), its log sink added;
//                     the --record file created with every channel (an error: exit 1)
//   arm               lock memory and check SCHED_FIFO (refused: an error when the backend
//                     drives hardware, a warning in simulation); arm the backend, unless the
//                     run waits for an operator (motion.start on_request, or the running marker
//                     of an unclean stop found in the state directory); write the marker
//   prepare the loop  the loop, its learned tables warm-started (a table there but unreadable
//                     ends the run: disarm, exit 1), the clock, CSV and report
//   start the loop    the RT thread, then the control service and systemd's READY=1
//   serve             signals, draining the rings into CSV/report/log/subscribers/live view, until
//   the
//                     loop is finished; periodic saves and systemd's watchdog pings run on
//                     threads of their own (tables/periodic_saver.hpp, app/systemd_notify.hpp)
//   stop              join the RT thread (the loop ramped its commands down), STOPPING=1, end
//                     the pings, no more periodic saves (one in progress is not waited for),
//                     last drain, the live view closed, the recording closed (an error: exit 1)
//   disarm            every board, before anything slow
//   save the tables   wait for a periodic save in progress; save when kept and the RT thread
//                     did not fail
//   shut down         flush the CSV, deactivate the controllers; the marker removed; the live
//                     view's log sink out of the logger
//   write the report  the JSON report, the RMS table, the summary line
//
// A phase that fails ends the run with its exit code (ExitCode). Stop signals are taken
// synchronously by the main thread only; the RT thread never sees them.
#pragma once

#include <jointd/hal/backend.hpp>
#include <jointd/rt/loop_clock.hpp>
#include <jointd/rt/rate_limited_counter.hpp>
#include <jointd/rt/rt_thread.hpp>

#include <signal.h>

#include <chrono>
#include <filesystem>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <spdlog/sinks/sink.h>

#include "app/daemon_app.hpp"
#include "app/fatal_signals.hpp"
#include "app/foxglove_parameters.hpp"
#include "app/run_report.hpp"
#include "app/systemd_notify.hpp"
#include "app/telemetry_csv.hpp"
#include "control/dispatcher.hpp"
#include "control/server.hpp"
#include "core/control_loop.hpp"
#include "live/balance_scene.hpp"
#include "live/foxglove_server.hpp"
#include "live/log_sink.hpp"
#include "live/recorder.hpp"
#include "service/daemon_service.hpp"
#include "tables/learned_tables.hpp"
#include "tables/periodic_saver.hpp"

namespace jointd::app {

class Daemon {
 public:
  Daemon(const RunOptions& options, const hal::Registry& backends);
  Daemon(const Daemon&) = delete;
  Daemon& operator=(const Daemon&) = delete;

  // All phases; the process's exit code.
  int run();

 private:
  using Clock = std::chrono::steady_clock;
  // The warnings the main thread raises about the RT thread, each at most every few seconds.
  struct Warnings {
    rt::RateLimitedCounter overruns;
    rt::RateLimitedCounter dropped_rows;
    core::StageBudgetWarnings stage_budgets;
  };

  // Each phase returns the exit code when the run ends there.
  std::optional<int> assemble();
  // Every output path of the run (report, telemetry, recording, state directory), tried.
  std::optional<int> check_output_paths();
  int run_assembled();  // the phases after assemble(), each of which may throw
  int abandon(const std::exception& error);
  std::optional<int> open_control_socket();
  std::optional<int> open_live_view();
  std::optional<int> open_recording();
  // /jointd/log's sink in the default logger, with a live view or a recording.
  void install_log_sink();
  std::optional<int> arm();
  std::optional<int> prepare_loop();
  void start_loop();
  void serve();
  void stop();
  void disarm();
  void save_tables();
  void shut_down();
  int write_report();

  rt::RtThreadConfig rt_thread_config() const;
  void take_stop_signal();
  void drain();
  void publish_health(Clock::time_point now);
  // Whether a message on `channel` goes anywhere (a subscribed client or the recording), so the
  // drain encodes only then.
  bool wanted(live::Channel channel) const noexcept;
  // One encoded message to the live view's subscribers and the recording, stamped with the
  // loop's time of the sample.
  void publish(live::Channel channel, double loop_time_s, std::string payload);
  void record(live::Channel channel, double loop_time_s, std::string_view payload);
  void publish_transforms(const core::TelemetryRow& row);
  void publish_balance(const core::TelemetryRow& row);
  void record_log_lines();
  void close_recording();
  // The state directory's marker of a running daemon; empty without a state directory.
  std::filesystem::path running_marker() const;
  void write_running_marker() const;
  void remove_running_marker() const;
  void warn(Warnings& warnings, Clock::time_point now) const;
  const config::DaemonSettings& daemon_settings() const noexcept { return assembly_.settings; }
  bool rt_failed() const { return !rt_thread_->failure().empty(); }

  const RunOptions& options_;
  const hal::Registry& backends_;
  sigset_t signals_{};
  // In the order they are made, so they go in reverse: the service before the thread it
  // reads, the thread before the loop, the loop before the backend in assembly_.
  Assembly assembly_;
  // From assembly to the end: a fatal signal or an uncaught exception stops the drives.
  std::optional<FatalSignalGuard> fatal_signals_;
  control::Dispatcher dispatcher_;
  std::unique_ptr<control::ControlServer> server_;
  // Foxglove's parameters through dispatcher_ (daemon.foxglove.parameters not off); outlives
  // live_'s thread.
  std::optional<FoxgloveParameters> foxglove_parameters_;
  std::unique_ptr<live::FoxgloveServer> live_;
  // In the default logger from install_log_sink() to shut_down(), before live_ goes.
  std::shared_ptr<live::LogSink> live_log_sink_;
  std::optional<live::Recorder> recorder_;  // --record, until the recording fails or closes
  bool recording_failed_ = false;           // an error exit at the end
  Clock::time_point next_health_;
  std::vector<std::string> joint_names_;             // for the live view's messages
  std::vector<hal::FootInfo> feet_;                  // the backend's, for the live view's messages
  std::optional<live::RobotPoses> robot_poses_;      // with hal.urdf
  std::optional<live::BalanceScene> balance_scene_;  // with it and the backend's feet
  core::WalkTotals walked_;                          // the cycles' steps and distance so far
  std::uint64_t live_start_ns_ = 0;                  // the loop's time 0 on the Unix clock
  std::unique_ptr<core::ControlLoop> loop_;
  std::optional<tables::LearnerGateway> learners_;
  std::optional<tables::LearnedTables> tables_;
  std::unique_ptr<rt::LoopClock> clock_;
  std::optional<TelemetryCsv> csv_;
  std::optional<RunReport> report_;
  Clock::time_point wall_start_;
  Clock::time_point wall_end_;
  std::optional<rt::RtThread> rt_thread_;
  std::optional<service::DaemonService> service_;
  std::optional<SystemdNotifier> systemd_;
  std::optional<WatchdogPinger> watchdog_;
  std::optional<tables::PeriodicSaver> saver_;
};

}  // namespace jointd::app
