// What a run leaves behind: per joint the RMS tracking error over the run and per motion cycle,
// the largest error, the steady state (mean square of the last cycles), the loop's timing, and
// whether the robot fell. Built off the RT thread from the loop's cycle records; written as the
// JSON of `--report` and printed as a table.
#pragma once

#include <jointd/rt/latency_histogram.hpp>
#include <jointd/rt/loop_clock.hpp>

#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <tuple>
#include <vector>

#include "core/control_loop.hpp"

namespace jointd::app {

struct JointResult {
  std::string name;
  std::vector<std::string> stack;
  std::vector<double> cycle_rms;      // rad
  std::vector<double> cycle_max_abs;  // rad
  // Per cycle: its learning was frozen in at least one tick (joints with learning stages only).
  std::vector<bool> cycle_learning_frozen;
  double max_abs = 0;   // rad, over all cycles
  bool learns = false;  // has trajectory-rate (learning) stages
};

// The balance over a run's cycles (those in which it was measured), for the report.
struct BalanceSummary {
  double min_margin = 0;            // m, over every cycle
  double steady_min_margin = 0;     // m, over the steady cycles
  double stance_min_margin = 0;     // m, over every cycle's stance phases
  double cop_excursion = 0;         // m, RMS of the cycles' excursions
  double steady_cop_excursion = 0;  // m, the same over the steady cycles
  double near_edge_s = 0;           // s, over every cycle

  static constexpr auto fields() {
    using B = BalanceSummary;
    constexpr double inf = std::numeric_limits<double>::infinity();
    return std::tuple{
        settings::number("min_margin_mm", &B::min_margin, -inf, inf, "mm",
                         "smallest margin of the centre of pressure in any cycle", 0.001),
        settings::number("steady_min_margin_mm", &B::steady_min_margin, -inf, inf, "mm",
                         "smallest margin in the steady cycles", 0.001),
        settings::number("stance_min_margin_mm", &B::stance_min_margin, -inf, inf, "mm",
                         "smallest margin in any cycle's stance phases (a gait's single "
                         "supports; every tick of other motions)",
                         0.001),
        settings::number("cop_excursion_mm", &B::cop_excursion, 0, inf, "mm",
                         "RMS over the cycles of the centre of pressure's excursion", 0.001),
        settings::number("steady_cop_excursion_mm", &B::steady_cop_excursion, 0, inf, "mm",
                         "the same over the steady cycles", 0.001),
        settings::number("near_edge_s", &B::near_edge_s, 0, inf, "s",
                         "time near the support polygon's edge over every cycle"),
    };
  }
};

// A walk over a run's gait cycles, for the report: the cycles' figures (core::CycleGait) summed,
// the ZMP error as the RMS over all their single-support time.
using GaitSummary = core::CycleGait;

// The learning supervisor at the end of the run.
struct SupervisorOutcome {
  core::SupervisorCounters counters;
  core::BalanceGuardCounters balance_guard;
  std::vector<std::string> frozen_joints;
  nlohmann::json delay_estimates;  // the learners' measured actuator delays, per joint
};

class RunReport {
 public:
  RunReport(const std::vector<core::JointStack>& joints, std::size_t steady_cycles);

  void add(const core::CycleRecord& record);

  // RMS over every completed cycle (rad): sqrt of the mean of the cycles' mean squares.
  double overall_rms(std::size_t joint) const;
  // RMS over the last `steady_cycles` completed cycles (rad).
  double steady_rms(std::size_t joint) const;
  const std::vector<JointResult>& joints() const noexcept { return joints_; }
  std::size_t cycles() const noexcept { return cycle_end_times_.size(); }
  bool fell() const noexcept;
  // The balance over the cycles that measured it; nullopt when none did.
  std::optional<BalanceSummary> balance() const;
  // The walk over the gait cycles; nullopt when no cycle took a step.
  std::optional<GaitSummary> gait() const;

  struct Timing {
    double simulated_s = 0;
    double wall_s = 0;
    bool lockstep = true;
    rt::ClockCounters clock;
    rt::LatencySummary latency;
    core::LoopCounters loop;
    core::StabiliserCounters stabiliser;
    nlohmann::json backend = nlohmann::json::object();  // service::backend_counters_json
    nlohmann::json stage_timing;                        // service::stage_timing_json
    nlohmann::json foxglove;                            // the live view's counters, when it ran
  };
  std::string to_json(const Timing& timing, const SupervisorOutcome& supervisor,
                      const std::string& config_file) const;
  // Per joint RMS in degrees, overall and steady; a run of more than one motion (`motions` the
  // library's names) one such table per motion, each over its own cycles.
  std::string table(const std::vector<std::string>& motions = {}) const;

 private:
  std::size_t steady_cycles_;
  std::vector<JointResult> joints_;
  std::vector<double> cycle_end_times_;
  std::vector<std::uint32_t> cycle_motion_;
  std::vector<double> cycle_max_tilt_;
  std::vector<double> cycle_min_height_;
  std::vector<core::CycleBalance> cycle_balance_;
  std::vector<core::CycleGait> cycle_gait_;
};

}  // namespace jointd::app
