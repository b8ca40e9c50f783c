// The loop's stage timing (core/stage_timing.hpp): each stage's time lands in its histogram and a
// time over its budget is counted; a controller plugin's instances add up into one figure a tick,
// each instance having its own figures too;
// timing off records nothing; the main thread's warnings come at most once an interval and name
// what grew. On the mock robot (tests/daemon/configs/mock_crouch.yaml), every stage of every tick
// is timed as often as it ran, and the loop does exactly the same with timing on or off.
#include <gtest/gtest.h>

#include <chrono>
#include <filesystem>
#include <string>
#include <vector>

#include "app/daemon_app.hpp"
#include "backends.hpp"
#include "core/stage_timing.hpp"

namespace jointd {
namespace {

using core::Stage;
using core::StageTiming;
using std::chrono::microseconds;

constexpr double kMicrosecond = 1e-6;

core::StageTimingSettings budgets_of(double read_s, double controller_s) {
  core::StageTimingSettings settings;
  settings.read = read_s;
  settings.controller = controller_s;
  return settings;
}

TEST(StageTiming, AStageOverItsBudgetIsCounted) {
  StageTiming timing(budgets_of(20 * kMicrosecond, 0), {}, {});
  // A start 50 us ago is a stage of at least 50 us; one from now is tens of nanoseconds.
  timing.record(Stage::kRead, timing.now() - microseconds(50));
  timing.record(Stage::kRead, timing.now());
  timing.record(Stage::kRead, timing.now());
  const core::StageSummary read = timing.stage(Stage::kRead);
  EXPECT_EQ(read.samples, 3u);
  EXPECT_EQ(read.over_budget, 1u);
  EXPECT_GE(read.max_us, 50);
  EXPECT_LT(read.p50_us, 20);
  EXPECT_EQ(read.budget_us, 20);
  EXPECT_EQ(timing.stage(Stage::kWrite).samples, 0u);
}

TEST(StageTiming, AControllersInstancesAddUpIntoOneFigureATickAndEachHasItsOwn) {
  StageTiming timing(budgets_of(0, 10 * kMicrosecond), {{"fam", false, 2}, {"pi", true, 1}},
                     {{0, "knee"}, {0, "hip"}, {1, "knee"}});
  // Tick 1: both FAM instances take 6 us (12 in the tick: over its 10 us), PI does not run.
  timing.add_controller({0, 0}, timing.now() - microseconds(6));
  timing.add_controller({0, 1}, timing.now() - microseconds(6));
  timing.close_tick();
  // Tick 2: FAM does not run, PI runs quickly.
  timing.add_controller({1, 2}, timing.now());
  timing.close_tick();
  // Tick 3: only the hip's FAM, 30 us.
  timing.add_controller({0, 1}, timing.now() - microseconds(30));
  timing.close_tick();
  const core::StageSummary fam = timing.controller(0);
  EXPECT_EQ(fam.samples, 2u);
  EXPECT_GE(fam.max_us, 30);
  EXPECT_LT(fam.p50_us, 30) << "12 us and 30 us: the median is the first's bucket";
  EXPECT_EQ(fam.over_budget, 2u);
  EXPECT_EQ(timing.controller(1).samples, 1u);
  EXPECT_EQ(timing.controller(1).over_budget, 0u);
  EXPECT_EQ(timing.entry_name(core::kStageCount + 1), "pi");
  EXPECT_EQ(timing.entry_count(), core::kStageCount + 2) << "the instances are no budget entries";

  ASSERT_EQ(timing.instances().size(), 3u);
  EXPECT_EQ(timing.instances()[1].joint, "hip");
  const core::StageSummary knee_fam = timing.instance(0);
  EXPECT_EQ(knee_fam.samples, 1u);
  EXPECT_GE(knee_fam.max_us, 6);
  EXPECT_LT(knee_fam.max_us, 12);
  const core::StageSummary hip_fam = timing.instance(1);
  EXPECT_EQ(hip_fam.samples, 2u);
  EXPECT_GE(hip_fam.max_us, 30);
  EXPECT_GE(hip_fam.p50_us, 5.5) << "6 us, truncated to its bucket";
  EXPECT_LT(hip_fam.p50_us, 12);
  EXPECT_EQ(hip_fam.budget_us, 0);
  EXPECT_EQ(hip_fam.over_budget, 0u);
  EXPECT_EQ(timing.instance(2).samples, 1u);
}

TEST(StageTiming, OffItRecordsNothing) {
  core::StageTimingSettings settings;
  settings.enabled = false;
  StageTiming timing(settings, {{"pi", true, 1}}, {{0, "knee"}});
  EXPECT_EQ(timing.now(), StageTiming::Time{0});
  timing.record(Stage::kTick, timing.now() - microseconds(5000));
  timing.add_controller({0, 0}, timing.now());
  timing.close_tick();
  EXPECT_EQ(timing.stage(Stage::kTick).samples, 0u);
  EXPECT_EQ(timing.controller(0).samples, 0u);
  EXPECT_EQ(timing.instance(0).samples, 0u);
}

// Over budget every 10 ms for 30 s: six lines, at 5, 10, ... 30 s, whose counts add up to all.
TEST(StageBudgetWarnings, AtMostOneLineAnIntervalNamingWhatGrew) {
  StageTiming timing(budgets_of(1 * kMicrosecond, 1 * kMicrosecond), {{"slow", false, 1}},
                     {{0, "hip"}});
  using Clock = core::StageBudgetWarnings::Clock;
  const Clock::time_point start{};
  core::StageBudgetWarnings warnings(timing, std::chrono::seconds(5), start);
  std::vector<std::string> lines;
  for (int poll = 1; poll <= 3000; ++poll) {
    timing.record(Stage::kRead, timing.now() - microseconds(10));
    if (poll % 3 == 0) {
      timing.add_controller({0, 0}, timing.now() - microseconds(10));
      timing.close_tick();
    }
    if (auto line = warnings.poll(start + std::chrono::milliseconds(10 * poll))) {
      lines.push_back(*line);
    }
  }
  ASSERT_EQ(lines.size(), 6u);
  EXPECT_EQ(
      lines[0].rfind("over budget in the last 5.0 s: read 500 times (budget 1 us, longest ", 0), 0u)
      << lines[0];
  EXPECT_NE(lines[0].find(" us), slow 166 times (budget 1 us, longest "), std::string::npos)
      << lines[0];
  EXPECT_NE(lines[0].find(" us); 666 in all"), std::string::npos) << lines[0];
  EXPECT_NE(lines[5].find("read 500 times"), std::string::npos) << lines[5];
  EXPECT_NE(lines[5].find("slow 167 times"), std::string::npos) << lines[5];
  EXPECT_NE(lines[5].find("; 4000 in all"), std::string::npos) << lines[5];
  // Nothing new: no line, however long it has been.
  EXPECT_FALSE(warnings.poll(start + std::chrono::hours(1)));
}

// The mock robot's three joints: the knee's [fam, pi], the hip's [pi], the elbow a servo.
app::Assembly armed_mock_crouch() {
  app::RunOptions options;
  options.config =
      std::filesystem::path(JOINTD_SOURCE_DIR) / "tests/daemon/configs/mock_crouch.yaml";
  options.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
  app::Assembly assembly = app::assemble(options, app::backend_registry());
  std::string why;
  EXPECT_TRUE(jointd::hal::arm_now(*assembly.backend, why)) << why;
  return assembly;
}

struct LoopRun {
  std::vector<core::TelemetryRow> rows;
  std::vector<core::StageSummary> stages;
  std::vector<core::StageSummary> controllers;
  std::vector<core::TimedController> timed;
  std::vector<core::TimedInstance> instances;
  std::vector<core::StageSummary> instance_figures;
};

LoopRun run_mock_crouch(bool timed, int ticks) {
  app::Assembly assembly = armed_mock_crouch();
  core::ControlLoop::Options options;
  options.stage_timing.enabled = timed;
  core::ControlLoop loop(*assembly.backend, std::move(assembly.stacks),
                         std::move(assembly.trajectory), options);
  loop.prepare();
  LoopRun run;
  for (int tick = 0; tick < ticks; ++tick) {
    loop.tick();
    loop.telemetry().drain([&](const core::TelemetryRow& row) { run.rows.push_back(row); });
  }
  for (std::size_t s = 0; s < core::kStageCount; ++s) {
    run.stages.push_back(loop.stage_timing().stage(static_cast<Stage>(s)));
  }
  run.timed = loop.stage_timing().controllers();
  for (std::size_t c = 0; c < run.timed.size(); ++c) {
    run.controllers.push_back(loop.stage_timing().controller(c));
  }
  run.instances = loop.stage_timing().instances();
  for (std::size_t i = 0; i < run.instances.size(); ++i) {
    run.instance_figures.push_back(loop.stage_timing().instance(i));
  }
  loop.shut_down();
  return run;
}

const core::StageSummary& stage(const LoopRun& run, Stage s) {
  return run.stages[static_cast<std::size_t>(s)];
}

TEST(StageTimingOfTheLoop, EveryStageIsTimedAsOftenAsItRan) {
  constexpr int kTicks = 1000;  // 4 s: the settle and most of a cycle
  const LoopRun run = run_mock_crouch(true, kTicks);
  for (Stage s : {Stage::kRead, Stage::kVelocity, Stage::kWrite, Stage::kAdvance, Stage::kTick}) {
    EXPECT_EQ(stage(run, s).samples, std::uint64_t{kTicks}) << static_cast<int>(s);
  }
  for (Stage s : {Stage::kTrajectory, Stage::kMotion, Stage::kSupervisor}) {
    EXPECT_EQ(stage(run, s).samples, std::uint64_t{kTicks / core::kTrajectoryDivider})
        << static_cast<int>(s);
  }
  EXPECT_EQ(stage(run, Stage::kBalance).samples, 0u) << "no balance estimate on the mock";
  for (const core::StageSummary& s : run.stages) {
    EXPECT_LE(s.p50_us, s.p99_us);
    EXPECT_LE(s.p99_us, s.max_us);
  }
  // A stage within another is never the longer: the tick holds the read, the trajectory task
  // its motion and supervisor parts.
  EXPECT_GE(stage(run, Stage::kTick).max_us, stage(run, Stage::kRead).max_us);
  EXPECT_GE(stage(run, Stage::kTrajectory).max_us, stage(run, Stage::kMotion).max_us);
  EXPECT_GE(stage(run, Stage::kTrajectory).max_us, stage(run, Stage::kSupervisor).max_us);
  EXPECT_GT(stage(run, Stage::kTick).p50_us, 0.0);

  ASSERT_EQ(run.timed.size(), 2u);
  EXPECT_EQ(run.timed[0].name, "fam");
  EXPECT_FALSE(run.timed[0].joint_rate);
  EXPECT_EQ(run.timed[0].instances, 1u);
  EXPECT_EQ(run.timed[1].name, "pi");
  EXPECT_TRUE(run.timed[1].joint_rate);
  EXPECT_EQ(run.timed[1].instances, 2u);
  EXPECT_EQ(run.controllers[0].samples, std::uint64_t{kTicks / core::kTrajectoryDivider});
  EXPECT_EQ(run.controllers[1].samples, std::uint64_t{kTicks}) << "armed from the start";
  EXPECT_GE(stage(run, Stage::kVelocity).max_us, run.controllers[1].max_us);
  EXPECT_GE(stage(run, Stage::kTrajectory).max_us, run.controllers[0].max_us);

  // Each instance, joint by joint: the knee's FAM and PI, the hip's PI; each as often as it ran,
  // none longer than its plugin's total.
  ASSERT_EQ(run.instances.size(), 3u);
  const std::vector<std::pair<std::size_t, std::string>> expected{
      {0, "knee"}, {1, "knee"}, {1, "hip"}};
  for (std::size_t i = 0; i < run.instances.size(); ++i) {
    EXPECT_EQ(run.instances[i].controller, expected[i].first) << i;
    EXPECT_EQ(run.instances[i].joint, expected[i].second) << i;
    const core::StageSummary& figures = run.instance_figures[i];
    EXPECT_EQ(figures.samples, run.controllers[run.instances[i].controller].samples) << i;
    EXPECT_LE(figures.p50_us, figures.p99_us) << i;
    EXPECT_LE(figures.p99_us, figures.max_us) << i;
    EXPECT_LE(figures.max_us, run.controllers[run.instances[i].controller].max_us) << i;
  }
}

TEST(StageTimingOfTheLoop, OnOrOffTheLoopDoesTheSame) {
  constexpr int kTicks = 1500;
  const LoopRun timed = run_mock_crouch(true, kTicks);
  const LoopRun untimed = run_mock_crouch(false, kTicks);
  ASSERT_EQ(timed.rows.size(), untimed.rows.size());
  ASSERT_GT(timed.rows.size(), 0u);
  for (std::size_t r = 0; r < timed.rows.size(); ++r) {
    ASSERT_EQ(timed.rows[r].joint_count, untimed.rows[r].joint_count);
    for (std::size_t j = 0; j < timed.rows[r].joint_count; ++j) {
      const core::JointSample& a = timed.rows[r].joints[j];
      const core::JointSample& b = untimed.rows[r].joints[j];
      ASSERT_EQ(a.desired, b.desired) << "row " << r << " joint " << j;
      ASSERT_EQ(a.measured, b.measured) << "row " << r << " joint " << j;
      ASSERT_EQ(a.correction, b.correction) << "row " << r << " joint " << j;
      ASSERT_EQ(a.command, b.command) << "row " << r << " joint " << j;
    }
  }
  EXPECT_EQ(stage(timed, Stage::kTick).samples, std::uint64_t{kTicks});
  for (const core::StageSummary& s : untimed.stages) EXPECT_EQ(s.samples, 0u);
  for (const core::StageSummary& c : untimed.controllers) EXPECT_EQ(c.samples, 0u);
}

}  // namespace
}  // namespace jointd
