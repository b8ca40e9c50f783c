#include "app/run_report.hpp"

#include <fmt/format.h>
#include <jointd/settings/fields.hpp>

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "control/field_json.hpp"

namespace jointd::app {

namespace {
// A standing robot tilts a few degrees at most; past this it has fallen over.
constexpr double kFallTilt = 0.6;  // rad, about 34 degrees

double rms_of_cycles(const std::vector<double>& cycle_rms, std::size_t first) {
  if (first >= cycle_rms.size()) return std::nan("");
  double sum_sq = 0;
  for (std::size_t i = first; i < cycle_rms.size(); ++i) sum_sq += cycle_rms[i] * cycle_rms[i];
  return std::sqrt(sum_sq / static_cast<double>(cycle_rms.size() - first));
}

}  // namespace

RunReport::RunReport(const std::vector<core::JointStack>& joints, std::size_t steady_cycles)
    : steady_cycles_(steady_cycles) {
  for (const auto& joint : joints) {
    JointResult result;
    result.name = joint.info.name;
    for (const auto& stage : joint.trajectory_stages)
      result.stack.push_back(stage->descriptor().name);
    result.learns = !joint.trajectory_stages.empty();
    if (joint.velocity_stage) result.stack.push_back(joint.velocity_stage->descriptor().name);
    joints_.push_back(std::move(result));
  }
}

void RunReport::add(const core::CycleRecord& record) {
  for (std::size_t j = 0; j < joints_.size() && j < record.joint_count; ++j) {
    joints_[j].cycle_rms.push_back(record.rms[j]);
    if (joints_[j].learns) {
      joints_[j].cycle_learning_frozen.push_back(((record.learning_frozen >> j) & 1u) != 0);
    }
    joints_[j].max_abs = std::max(joints_[j].max_abs, record.max_abs[j]);
    joints_[j].cycle_max_abs.push_back(record.max_abs[j]);
  }
  cycle_end_times_.push_back(record.end_time);
  cycle_motion_.push_back(record.motion);
  cycle_max_tilt_.push_back(record.max_tilt);
  cycle_min_height_.push_back(record.min_height);
  cycle_balance_.push_back(record.balance);
  cycle_gait_.push_back(record.gait);
}

std::optional<GaitSummary> RunReport::gait() const {
  core::WalkTotals walk;
  for (const core::CycleGait& g : cycle_gait_) walk.add(g);
  const GaitSummary out = walk.total();
  if (out.steps == 0) return std::nullopt;
  return out;
}

std::optional<BalanceSummary> RunReport::balance() const {
  const std::size_t steady_from = cycles() > steady_cycles_ ? cycles() - steady_cycles_ : 0;
  BalanceSummary out;
  double sum_sq = 0, steady_sum_sq = 0;
  std::size_t measured = 0, steady_measured = 0;
  for (std::size_t c = 0; c < cycle_balance_.size(); ++c) {
    const core::CycleBalance& b = cycle_balance_[c];
    if (b.measured_s <= 0) continue;
    out.min_margin = measured == 0 ? b.min_margin : std::min(out.min_margin, b.min_margin);
    out.stance_min_margin =
        measured == 0 ? b.stance_min_margin : std::min(out.stance_min_margin, b.stance_min_margin);
    sum_sq += b.cop_excursion * b.cop_excursion;
    out.near_edge_s += b.near_edge_s;
    ++measured;
    if (c >= steady_from) {
      out.steady_min_margin =
          steady_measured == 0 ? b.min_margin : std::min(out.steady_min_margin, b.min_margin);
      steady_sum_sq += b.cop_excursion * b.cop_excursion;
      ++steady_measured;
    }
  }
  if (measured == 0) return std::nullopt;
  out.cop_excursion = std::sqrt(sum_sq / static_cast<double>(measured));
  if (steady_measured > 0) {
    out.steady_cop_excursion = std::sqrt(steady_sum_sq / static_cast<double>(steady_measured));
  }
  return out;
}

double RunReport::overall_rms(std::size_t joint) const {
  return rms_of_cycles(joints_[joint].cycle_rms, 0);
}

double RunReport::steady_rms(std::size_t joint) const {
  const auto& cycles = joints_[joint].cycle_rms;
  return rms_of_cycles(cycles, cycles.size() > steady_cycles_ ? cycles.size() - steady_cycles_ : 0);
}

bool RunReport::fell() const noexcept {
  return std::any_of(cycle_max_tilt_.begin(), cycle_max_tilt_.end(),
                     [](double tilt) { return tilt > kFallTilt; });
}

std::string RunReport::to_json(const Timing& timing, const SupervisorOutcome& supervisor,
                               const std::string& config_file) const {
  nlohmann::json out;
  out["config"] = config_file;
  out["lockstep"] = timing.lockstep;
  out["simulated_s"] = timing.simulated_s;
  out["wall_s"] = timing.wall_s;
  out["realtime_factor"] = timing.wall_s > 0 ? timing.simulated_s / timing.wall_s : 0.0;
  control::add_fields(out, timing.loop);
  control::add_fields(out, timing.clock);
  out["latency_us"] = control::latency_json(timing.latency);
  out["cycles"] = cycles();
  out["steady_cycles"] = std::min(steady_cycles_, cycles());
  out["fell"] = fell();
  nlohmann::json joints = nlohmann::json::array();
  for (std::size_t j = 0; j < joints_.size(); ++j) {
    const JointResult& r = joints_[j];
    nlohmann::json cycle_rms = nlohmann::json::array();
    for (double v : r.cycle_rms) cycle_rms.push_back(settings::degrees(v));
    nlohmann::json joint = {
        {"name", r.name},
        {"stack", r.stack},
        {"rms_deg", r.cycle_rms.empty() ? 0.0 : settings::degrees(overall_rms(j))},
        {"steady_rms_deg", r.cycle_rms.empty() ? 0.0 : settings::degrees(steady_rms(j))},
        {"max_deg", settings::degrees(r.max_abs)},
        {"cycle_rms_deg", cycle_rms}};
    if (r.learns) joint["cycle_learning_frozen"] = r.cycle_learning_frozen;
    joints.push_back(std::move(joint));
  }
  out["joints"] = joints;
  out["supervisor"] = control::fields_json(supervisor.counters);
  out["stabiliser"] = control::fields_json(timing.stabiliser);
  control::add_fields(out["supervisor"], supervisor.balance_guard);
  out["supervisor"]["frozen_joints"] = supervisor.frozen_joints;
  if (!supervisor.delay_estimates.is_null()) out["delay_estimates"] = supervisor.delay_estimates;
  out["backend"] = timing.backend;
  out["stage_timing"] = timing.stage_timing;
  if (!timing.foxglove.is_null()) out["foxglove"] = timing.foxglove;
  nlohmann::json cycle_list = nlohmann::json::array();
  for (std::size_t c = 0; c < cycles(); ++c) {
    cycle_list.push_back({{"cycle", c},
                          {"end_s", cycle_end_times_[c]},
                          {"max_tilt_deg", settings::degrees(cycle_max_tilt_[c])},
                          {"min_pelvis_height_m", cycle_min_height_[c]}});
  }
  out["cycle_summary"] = cycle_list;
  if (const std::optional<BalanceSummary> summary = balance()) {
    nlohmann::json per_cycle = nlohmann::json::array();
    for (const core::CycleBalance& b : cycle_balance_) per_cycle.push_back(control::fields_json(b));
    out["balance"] = control::fields_json(*summary);
    out["balance"]["cycles"] = std::move(per_cycle);
  }
  if (const std::optional<GaitSummary> summary = gait()) {
    nlohmann::json per_cycle = nlohmann::json::array();
    for (const core::CycleGait& g : cycle_gait_) per_cycle.push_back(control::fields_json(g));
    out["gait"] = control::fields_json(*summary);
    out["gait"]["cycles"] = std::move(per_cycle);
  }
  return out.dump(2) + "\n";
}

std::string RunReport::table(const std::vector<std::string>& motions) const {
  std::vector<std::uint32_t> ran;  // in the order they first ran
  for (const std::uint32_t motion : cycle_motion_) {
    if (std::find(ran.begin(), ran.end(), motion) == ran.end()) ran.push_back(motion);
  }
  const auto header = [] {
    return fmt::format("{:<18} {:<10} {:>10} {:>12} {:>9}\n", "joint", "stack", "RMS [deg]",
                       "steady [deg]", "max [deg]");
  };
  const auto row = [](const JointResult& r, double rms, double steady, double max_abs) {
    std::string stack;
    for (const auto& s : r.stack) stack += (stack.empty() ? "" : "+") + s;
    return fmt::format("{:<18} {:<10} {:>10.3f} {:>12.3f} {:>9.3f}\n", r.name,
                       stack.empty() ? "-" : stack, settings::degrees(rms),
                       settings::degrees(steady), settings::degrees(max_abs));
  };
  std::string text;
  if (ran.size() <= 1 || motions.empty()) {
    text = header();
    for (std::size_t j = 0; j < joints_.size(); ++j) {
      if (joints_[j].cycle_rms.empty()) continue;
      text += row(joints_[j], overall_rms(j), steady_rms(j), joints_[j].max_abs);
    }
  } else {
    // Each motion's cycles apart: one RMS over two motions' cycles would say neither's.
    for (const std::uint32_t motion : ran) {
      std::vector<std::size_t> cycles;
      for (std::size_t c = 0; c < cycle_motion_.size(); ++c) {
        if (cycle_motion_[c] == motion) cycles.push_back(c);
      }
      text += fmt::format("motion {}: {} cycles\n", motion < motions.size() ? motions[motion] : "?",
                          cycles.size());
      text += header();
      for (const JointResult& r : joints_) {
        if (r.cycle_rms.size() < cycle_motion_.size()) continue;
        std::vector<double> rms, largest;
        for (const std::size_t c : cycles) {
          rms.push_back(r.cycle_rms[c]);
          largest.push_back(r.cycle_max_abs[c]);
        }
        const std::size_t steady_from =
            rms.size() > steady_cycles_ ? rms.size() - steady_cycles_ : 0;
        text += row(r, rms_of_cycles(rms, 0), rms_of_cycles(rms, steady_from),
                    *std::max_element(largest.begin(), largest.end()));
      }
    }
  }
  text += fmt::format("{} cycles{}\n", cycles(), fell() ? "; the robot FELL" : "");
  if (const std::optional<GaitSummary> g = gait()) {
    text += fmt::format(
        "gait: walked {:.3f} m in {} steps, ZMP error {:.1f} mm RMS in single support\n",
        g->distance, g->steps, g->zmp_error * 1e3);
  }
  if (const std::optional<BalanceSummary> b = balance()) {
    text +=
        fmt::format("balance: smallest margin {:.1f} mm (steady {:.1f}), CoP excursion {:.1f} mm\n",
                    b->min_margin * 1e3, b->steady_min_margin * 1e3, b->cop_excursion * 1e3);
  }
  return text;
}

}  // namespace jointd::app
