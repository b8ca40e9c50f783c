// The control socket's methods over a running daemon (docs/control-socket.md), registered with the
// dispatcher: joints.list and stats (StatusService), params.list/get/set (ParamService, every rule
// of a value in loader/param_policy.hpp), learning.set and tables.save/load/reset
// (TableService), all selecting joints through one JointSelector; drives.arm/disarm and
// motion.start/stop (DrivesService); setpoints.start/send/stop (StreamService); a controlled stop
// and the per-cycle RMS stream are simple enough to live here.
//
// One caller at a time (the dispatcher serializes its callers): it is the single writer of every
// controller's parameter triple buffer.
#pragma once

#include <jointd/rt/loop_clock.hpp>

#include <functional>

#include "control/dispatcher.hpp"
#include "core/control_loop.hpp"
#include "service/drives_service.hpp"
#include "service/joint_selector.hpp"
#include "service/param_service.hpp"
#include "service/status_service.hpp"
#include "service/stream_service.hpp"
#include "service/table_service.hpp"
#include "tables/learned_tables.hpp"

namespace jointd::service {

class DaemonService {
 public:
  DaemonService(core::ControlLoop& loop, const rt::LoopClock& clock, tables::LearnedTables& tables,
                JointGroups groups);

  void add_methods(control::Dispatcher& dispatcher);
  // What `stats` reports under `key` (the servers' connection counts: "control", "foxglove").
  void add_stats_section(std::string key, std::function<control::Json()> source) {
    status_.add_stats_section(std::move(key), std::move(source));
  }
  control::Json stats() const { return status_.stats(); }
  // The main thread: the set-point stream's events for the log (StreamService::events).
  std::vector<std::string> stream_events() { return stream_.events(); }

  // Every answered params.set's changes, as ParamService::on_change has them.
  void on_param_change(std::function<void(const control::Json& changes)> listener) {
    params_.on_change(std::move(listener));
  }

  // The "cycle" notification of the "cycles" stream.
  control::Json cycle_notification(const core::CycleRecord& record) const {
    return status_.cycle_notification(record);
  }

 private:
  void add_stream_methods(control::Dispatcher& dispatcher);
  void add_run_methods(control::Dispatcher& dispatcher);

  core::ControlLoop& loop_;
  JointSelector selector_;
  ParamService params_;
  TableService tables_;
  StatusService status_;
  DrivesService drives_;
  StreamService stream_;
};

}  // namespace jointd::service
