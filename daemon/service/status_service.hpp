// What the daemon tells about itself: joints.list (hardware, stacks, learning, groups), stats
// (the loop's, the clock's and the supervisor's declared counters, the backend's own counters,
// the stages' timing, per-joint RMS, board health, the servers' connections) and the "cycle"
// notification of the "cycles" stream.
#pragma once

#include <jointd/rt/loop_clock.hpp>

#include <cstddef>
#include <functional>
#include <string>
#include <utility>
#include <vector>

#include "control/json_rpc.hpp"
#include "core/control_loop.hpp"
#include "service/joint_selector.hpp"

namespace jointd::service {

// The backend's own counters (hal::Backend::read_counters: the CAN host's lost, late and
// duplicated frames, recoveries, latches, ...) as an object of key → value; {} for a backend
// without any. `stats` and the run report show it as "backend".
control::Json backend_counters_json(const hal::Backend& backend);
// The learners' measured actuator delays, one entry per joint that has one (stats, the report,
// /jointd/health).
control::Json delay_estimates_json(const core::LearningSupervisor& supervisor,
                                   const std::vector<core::JointStack>& joints);

// Where the loop's ticks spend their time (core/stage_timing.hpp): each stage and each controller
// plugin with its figures (core::StageSummary), in tick order. `stats`, the run report and the
// live view's health show it as "stage_timing".
control::Json stage_timing_json(const core::StageTiming& timing);

class StatusService {
 public:
  StatusService(core::ControlLoop& loop, const rt::LoopClock& clock, const JointSelector& selector);

  // What `stats` reports under `key` (the servers' connection counts: "control", "foxglove").
  void add_stats_section(std::string key, std::function<control::Json()> source) {
    stats_sections_.emplace_back(std::move(key), std::move(source));
  }

  control::Json joints_list() const;
  control::Json stats() const;
  control::Json cycle_notification(const core::CycleRecord& record) const;

 private:
  control::Json joints_stats() const;
  control::Json boards_stats() const;

  core::ControlLoop& loop_;
  const rt::LoopClock& clock_;
  const JointSelector& selector_;
  std::vector<std::pair<std::string, std::function<control::Json()>>> stats_sections_;
};

}  // namespace jointd::service
