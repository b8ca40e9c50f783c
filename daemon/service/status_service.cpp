#include "service/status_service.hpp"

#include <jointd/settings/fields.hpp>

#include <algorithm>
#include <array>
#include <string>

#include "control/field_json.hpp"
#include "service/drives_service.hpp"
#include "service/service_support.hpp"

namespace jointd::service {

using control::Json;

namespace {

const char* actuator_name(hal::ActuatorKind kind) {
  return kind == hal::ActuatorKind::kServo ? "servo" : "dc_motor";
}

}  // namespace

Json backend_counters_json(const hal::Backend& backend) {
  std::array<hal::CounterReading, 64> readings;
  const std::size_t count = backend.read_counters(readings);
  Json counters = Json::object();
  for (std::size_t i = 0; i < count; ++i)
    counters[std::string(readings[i].key)] = readings[i].value;
  return counters;
}

Json stage_timing_json(const core::StageTiming& timing) {
  Json stages = Json::array();
  for (std::size_t s = 0; s < core::kStageCount; ++s) {
    Json stage{{"name", core::kStages[s].name}};
    control::add_fields(stage, timing.stage(static_cast<core::Stage>(s)));
    stages.push_back(std::move(stage));
  }
  Json controllers = Json::array();
  for (std::size_t c = 0; c < timing.controllers().size(); ++c) {
    const core::TimedController& controller = timing.controllers()[c];
    Json entry{{"name", controller.name},
               {"rate", controller.joint_rate ? "joint" : "trajectory"},
               {"instances", controller.instances}};
    control::add_fields(entry, timing.controller(c));
    Json joints = Json::array();
    for (std::size_t i = 0; i < timing.instances().size(); ++i) {
      if (timing.instances()[i].controller != c) continue;
      Json instance{{"joint", timing.instances()[i].joint}};
      control::add_fields(instance, timing.instance(i));
      joints.push_back(std::move(instance));
    }
    entry["joints"] = std::move(joints);
    controllers.push_back(std::move(entry));
  }
  return Json{{"enabled", timing.enabled()},
              {"stages", std::move(stages)},
              {"controllers", std::move(controllers)}};
}

StatusService::StatusService(core::ControlLoop& loop, const rt::LoopClock& clock,
                             const JointSelector& selector)
    : loop_(loop), clock_(clock), selector_(selector) {}

Json StatusService::joints_list() const {
  Json joints = Json::array();
  const auto& stacks = loop_.joints();
  for (std::size_t j = 0; j < stacks.size(); ++j) {
    const hal::JointInfo& info = stacks[j].info;
    Json stack = Json::array();
    bool learns = false;
    for (const core::ControllerInstance* stage : stages_of(stacks[j])) {
      stack.push_back(stage->descriptor().name);
      learns = learns || stage->learner() != nullptr;
    }
    Json joint{{"name", info.name},
               {"actuator", actuator_name(info.actuator)},
               {"board", info.board},
               {"channel", info.channel},
               {"command_limit", info.command_limit},
               {"range_rad", {info.position_min, info.position_max}},
               {"stack", std::move(stack)}};
    if (learns) joint["learning"] = learning_mode(loop_.supervisor(), j);
    joints.push_back(std::move(joint));
  }
  Json groups = Json::object();
  for (const auto& [name, members] : selector_.groups()) {
    Json list = Json::array();
    for (std::size_t j : members) list.push_back(stacks[j].info.name);
    groups[name] = std::move(list);
  }
  return Json{{"joints", std::move(joints)}, {"groups", std::move(groups)}};
}

Json delay_estimates_json(const core::LearningSupervisor& supervisor,
                          const std::vector<core::JointStack>& joints) {
  Json estimates = Json::array();
  for (std::size_t j = 0; j < joints.size(); ++j) {
    const core::JointDelayEstimate estimate = supervisor.delay_estimate(j);
    if (!estimate.valid) continue;
    Json entry = control::fields_json(estimate);
    entry["joint"] = joints[j].info.name;
    estimates.push_back(std::move(entry));
  }
  return estimates;
}

Json StatusService::joints_stats() const {
  Json joints = Json::array();
  const auto& stacks = loop_.joints();
  for (std::size_t j = 0; j < stacks.size(); ++j) {
    Json joint{{"name", stacks[j].info.name},
               {"last_cycle_rms_deg", settings::degrees(loop_.last_cycle_rms(j))}};
    if (std::any_of(stacks[j].trajectory_stages.begin(), stacks[j].trajectory_stages.end(),
                    [](const auto& stage) { return stage->learner() != nullptr; })) {
      joint["learning"] = learning_mode(loop_.supervisor(), j);
      joint["frozen_by_supervisor"] = loop_.supervisor().frozen(j);
    }
    joints.push_back(std::move(joint));
  }
  return joints;
}

Json StatusService::boards_stats() const {
  Json boards = Json::array();
  for (std::size_t b = 0; b < loop_.board_count(); ++b) {
    const hal::BoardHealth health = loop_.board_health(b);
    boards.push_back(Json{{"board", b},
                          {"online", health.online},
                          {"armed", health.armed},
                          {"fault_bits", health.fault_bits},
                          {"stale_ticks", health.stale_ticks},
                          {"frames_lost", health.frames_lost}});
  }
  return boards;
}

Json StatusService::stats() const {
  const core::LoopCounters loop = loop_.counters();
  const rt::ClockCounters clock = clock_.counters();
  const rt::LatencySummary latency = clock_.latency().snapshot().summary();
  const core::SupervisorCounters supervisor = loop_.supervisor().counters();
  Json stats{{"time_s", loop_.time()},
             {"running", !loop_.finished()},
             {"motion_running", loop_.motion_running()},
             {"motion_waiting", loop_.motion_waiting()},
             {"drives", drives_name(loop_.drives())},
             {"latency_us", control::latency_json(latency)},
             {"supervisor", control::fields_json(supervisor)},
             {"backend", backend_counters_json(loop_.backend())},
             {"stage_timing", stage_timing_json(loop_.stage_timing())},
             {"joints", joints_stats()},
             {"boards", boards_stats()}};
  control::add_fields(stats["supervisor"], loop_.balance_guard_counters());
  stats["delay_estimates"] = delay_estimates_json(loop_.supervisor(), loop_.joints());
  stats["stabiliser"] = control::fields_json(loop_.stabiliser_counters());
  if (loop_.balance_estimated()) {
    stats["last_cycle_balance"] = control::fields_json(loop_.last_cycle_balance());
  }
  stats["last_cycle_gait"] = control::fields_json(loop_.last_cycle_gait());
  control::add_fields(stats, loop);
  control::add_fields(stats, clock);
  for (const auto& [key, source] : stats_sections_) stats[key] = source();
  return stats;
}

Json StatusService::cycle_notification(const core::CycleRecord& record) const {
  Json rms = Json::object();
  Json largest = Json::object();
  const auto& stacks = loop_.joints();
  for (std::size_t j = 0; j < record.joint_count && j < stacks.size(); ++j) {
    rms[stacks[j].info.name] = settings::degrees(record.rms[j]);
    largest[stacks[j].info.name] = settings::degrees(record.max_abs[j]);
  }
  Json params{{"cycle", record.cycle},
              {"motion", loop_.trajectory().names()[record.motion]},
              {"drives", drives_name(loop_.drives())},
              {"end_time_s", record.end_time},
              {"rms_deg", std::move(rms)},
              {"max_deg", std::move(largest)}};
  if (loop_.balance_estimated()) params["balance"] = control::fields_json(record.balance);
  if (record.gait.steps > 0) params["gait"] = control::fields_json(record.gait);
  return control::notification_message("cycle", std::move(params));
}

}  // namespace jointd::service
