#include "app/config_reference.hpp"

#include <jointd/rt/loop_clock.hpp>
#include <jointd/settings/field_table.hpp>

#include <array>

#include "balance/balance_estimator.hpp"
#include "config/daemon_config.hpp"
#include "config/gait_file.hpp"
#include "config/motion_file.hpp"
#include "control/control_settings.hpp"
#include "core/balance_guard.hpp"
#include "core/control_loop.hpp"
#include "core/gait_stabiliser.hpp"
#include "core/learning_supervisor.hpp"
#include "core/stage_timing.hpp"
#include "core/streamed_setpoints.hpp"
#include "live/live_settings.hpp"
#include "motion/gait_plan.hpp"

namespace jointd::app {

namespace {

// The process's sections: itself, its control socket, its live view, its stages' timing.
std::string process_sections() {
  std::string text = settings::section_table<config::DaemonSettings>(
      "daemon", "The process and its real-time thread.", config::kDaemonExtraKeys);
  text += settings::section_table<control::ControlSettings>(
      "daemon.control", "The control socket (docs/control-socket.md).", config::kControlExtraKeys);
  text += settings::section_table<live::FoxgloveSettings>(
      "daemon.foxglove", "The live view, a Foxglove WebSocket server (docs/live-view.md).");
  text += settings::section_table<core::StageTimingSettings>(
      "daemon.stage_timing",
      "The time each stage of each tick takes (docs/performance.md, \"Where a tick's time "
      "goes\"): each `*_us` key is the budget of what it names (0 = none), `controller_us` that "
      "of each controller plugin (all its instances in a tick). A stage over its budget is "
      "counted (`over_budget` in `stage_timing` of stats and the report) and logged, at most "
      "every 5 s.");
  return text;
}

// A motion file's keys, by its shape (docs/motions.md).
std::string motion_file_sections() {
  std::string text = settings::section_table<settings::NoFields>(
      "<motion file> (shape: keyframes)",
      "A keyframed motion file (docs/motions.md): the periodic interpolant of its keyframes, "
      "checked against the joints' ranges and `motion.limits` when it is loaded.",
      config::kKeyframedFileKeys);
  text += settings::section_table<settings::NoFields>(
      "<motion file>.keyframes[k]",
      "Keyframe k of N: on the grid (phase k / N) or, in a file whose every keyframe has "
      "`time_s`, at time_s / period_s.",
      config::kKeyframeKeys);
  text += settings::section_table<settings::NoFields>(
      "<motion file> (shape: raised_cosine, two_harmonics)",
      "A motion of one of the shapes the paper's crouch and the stepping gait were written as "
      "(docs/motions.md), its parameters per joint.",
      config::kShapedFileKeys);
  text += settings::section_table<config::RaisedCosineJoint>(
      "<motion file>.joints.<joint> (raised_cosine)",
      "The path rest + amplitude (1 − cos 2π phase) / 2, still at phase 0 and 0.5.");
  text += settings::section_table<config::TwoHarmonicsJoint>(
      "<motion file>.joints.<joint> (two_harmonics)",
      "The path rest + first (sin 2π(phase + shift) − sin 2π shift) + second (sin 4π(phase + "
      "shift) − sin 4π shift), at rest at phase 0.");
  text += settings::section_table<motion::GaitParameters>(
      "<motion file> (shape: gait)",
      "A motion file of the walking gait (docs/motions.md, \"Gait\"): the walking pattern, "
      "planned and solved on `hal.urdf` when the motion is loaded; the motion's `period_s` in "
      "the config replaces two steps' `step_period_s`.",
      config::kGaitExtraKeys);
  return text;
}

// What the loop drives and how: the motions, the supervisor, the balance, streamed set-points.
std::string loop_sections() {
  std::string text = settings::section_table<config::MotionSettings>(
      "motion", "The motions the run drives (docs/motions.md).", config::kMotionExtraKeys);
  text += settings::section_table<config::MotionEntry>(
      "motion.motions.<name>", "One motion of the library: a motion file (docs/motions.md).");
  text += motion_file_sections();
  text += settings::section_table<config::MotionLimits>(
      "motion.limits.<joint>",
      "A joint's limits, which every motion file's path is checked against when it is loaded; "
      "`motion.limits.defaults` for every joint first.");
  text += settings::section_table<settings::NoFields>(
      "joints", "Each joint's controllers and their parameters (docs/running.md), in layers.",
      config::kJointsExtraKeys);
  text += settings::section_table<config::JointSpec>(
      "joints.<layer>",
      "A layer of joint settings: `joints.defaults` (every joint) or "
      "`joints.settings.<group or joint>`. A key a layer leaves out keeps what the layers before "
      "set.",
      config::kJointLayerExtraKeys);
  text += settings::section_table<core::SupervisorSettings>(
      "supervisor", "The learning supervisor, which guards every learning stage.");
  static constexpr std::array kBalanceExtraKeys{
      settings::ExtraKey{"guard", "map", "",
                         "the learning supervisor's balance guard: `balance.guard` below"},
      settings::ExtraKey{"stabiliser", "map", "",
                         "a gait motion's balance stabiliser: `balance.stabiliser` below"}};
  text += settings::section_table<balance::BalanceSettings>(
      "balance",
      "The balance estimate from the feet's load cells (docs/balance.md): centre of pressure, "
      "support polygon, margin, every tick.",
      kBalanceExtraKeys);
  text += settings::section_table<core::BalanceGuardSettings>(
      "balance.guard",
      "The learning supervisor's balance guard (docs/balance.md): holds every learner when the "
      "margin's trend points to a fall. Acts only with the supervisor on and a balance estimate.");
  text += settings::section_table<core::StabiliserSettings>(
      "balance.stabiliser",
      "A gait motion's balance stabiliser (docs/balance.md): shifts the pelvis against the feet "
      "from the measured ZMP's error against the plan's, through the legs' Jacobian the gait "
      "solved when it was loaded. Acts only on a gait, with a balance estimate.");
  text += settings::section_table<core::StreamSettings>(
      "setpoints",
      "Set-points streamed from outside over the control socket (docs/motions.md, "
      "\"Streaming\"); each joint's velocity limit is its `motion.limits` one.");
  return text;
}

// The counters of the daemon's own parts, as rows of the counters' table.
std::string daemon_counter_rows() {
  std::string text = settings::counter_rows<core::LoopCounters>("", "the loop");
  text += settings::counter_rows<rt::ClockCounters>("", "the clock");
  text += settings::counter_rows<core::SupervisorCounters>("supervisor.", "the supervisor");
  text += settings::counter_rows<core::BalanceGuardCounters>("supervisor.", "the balance guard");
  text += settings::counter_rows<core::StreamCounters>("setpoints.", "the set-point stream");
  text += settings::counter_rows<core::StabiliserCounters>("stabiliser.", "the gait's stabiliser");
  text += settings::counter_rows<core::StageSummary>(
      "stage_timing.stages[i].",
      "each stage of the tick, and each controller plugin in "
      "`stage_timing.controllers[i]`");
  text += settings::counter_rows<core::CycleGait>(
      "gait.", "a gait's cycles (the report sums them; `stats` has the last as `last_cycle_gait`)");
  return text;
}

}  // namespace

std::string config_reference(std::string_view backend_sections, std::string_view backend_counters) {
  std::string text = process_sections() + loop_sections();
  text += backend_sections;
  text +=
      "### Counters\n\n"
      "Published by `jointctl stats` and written to the run report under these keys.\n\n"
      "| key | counted by | meaning |\n|---|---|---|\n";
  text += daemon_counter_rows();
  text += backend_counters;
  return text;
}

}  // namespace jointd::app
