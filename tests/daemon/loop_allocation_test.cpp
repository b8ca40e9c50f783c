// After activation the RT thread allocates nothing: the whole 250 Hz tick — HAL read and write,
// trajectory (a motion file's periodic interpolant, tests/daemon/configs/mock_crouch_motion.yaml;
// the shapes of the paper's motions in a test of their own),
// FAM and PI through the plugin ABI, parameter hand-off, cycle statistics and telemetry rows, a
// learned table's export and import through the mailbox, a NaN reading and its fault report,
// disarming, arming and starting the waiting motion, and the stream mode of set-points from outside
// — runs under the counting allocator for several motion cycles, every stage timed (with budgets
// of a nanosecond, so each is counted over its budget too). So do the learning supervisor's
// decisions, each an event for the main thread.
#include <gtest/gtest.h>

#include <jointd/can_board_sim/can_sim_backend.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <thread>
#include <vector>

#include "allocation_counter.hpp"
#include "app/daemon_app.hpp"
#include "backends.hpp"
#include "faulty_backend.hpp"
#include "loader/params.hpp"

namespace jointd {
namespace {

// The config at `path` (in the source tree) assembled with the built plugins.
app::Assembly assemble(const char* path) {
  app::RunOptions options;
  options.config = std::filesystem::path(JOINTD_SOURCE_DIR) / path;
  options.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
  return app::assemble(options, app::backend_registry());
}

// The daemon tests' three mock joints, assembled and armed.
app::Assembly armed_mock_crouch() {
  app::Assembly assembly = assemble("tests/daemon/configs/mock_crouch.yaml");
  std::string why;
  EXPECT_TRUE(jointd::hal::arm_now(*assembly.backend, why)) << why;
  return assembly;
}

// Every stage's budget a nanosecond: each timed stage is over it.
core::StageTimingSettings nanosecond_budgets() {
  core::StageTimingSettings timing;
  for (double* budget :
       {&timing.read, &timing.balance, &timing.trajectory, &timing.motion, &timing.supervisor,
        &timing.velocity, &timing.write, &timing.advance, &timing.tick, &timing.controller}) {
    *budget = 1e-9;
  }
  return timing;
}

TEST(ControlLoopAllocation, RtThreadAllocatesNothingAfterActivation) {
  app::Assembly assembly = armed_mock_crouch();
  test::FaultyBackend backend(*assembly.backend, 0);
  core::ControlLoop::Options options;
  options.stage_timing = nanosecond_budgets();
  core::ControlLoop loop(backend, std::move(assembly.stacks), std::move(assembly.trajectory),
                         options);
  loop.prepare();

  // A runtime parameter change while the loop runs: its hand-off must not allocate either.
  core::ControllerInstance& fam = *loop.joints()[0].trajectory_stages.at(0);
  std::vector<double> tweaked(fam.params().begin(), fam.params().end());
  ASSERT_EQ(loader::set_param(fam.descriptor(), tweaked, "alpha", 0.02), "");

  // Published before the RT thread starts, so its first tick takes the new values for sure.
  fam.publish_params(tweaked);
  // Ticks first .. first + count of the run, with a NaN reading, a disarm, an arm and a motion
  // start on the way.
  const auto run_ticks = [&loop, &backend](int first, int count) {
    std::thread rt([&loop, &backend, first, count] {
      test::count_allocations_on_this_thread();
      for (int tick = first; tick < first + count; ++tick) {
        if (tick == 250 * 3) backend.not_a_number = true;
        if (tick == 250 * 3 + 50) backend.not_a_number = false;
        if (tick == 250 * 5) loop.request_drives(false);
        if (tick == 250 * 5 + 50) loop.request_drives(true);
        if (tick == 250 * 5 + 100) loop.request_motion(true);
        loop.tick();
      }
    });
    rt.join();
  };
  // The table's export and then its import, served by the RT thread from the mailbox, into and
  // from buffers the requester allocated.
  std::vector<std::byte> blob(fam.learner()->state_size(fam.handle()));
  std::vector<std::byte> import(blob.size() + core::ControlLoop::kErrorTextSize);
  const std::size_t before = test::allocations_on_marked_threads();
  const auto exported = loop.mailbox().try_post({core::ControlLoop::kExportState, 0, blob});
  ASSERT_TRUE(exported);
  run_ticks(0, 250 * 5);  // settle + 2 cycles of 2 s
  const auto export_done = loop.mailbox().try_collect(*exported);
  ASSERT_TRUE(export_done);
  EXPECT_EQ(export_done->status, 0);
  std::copy(blob.begin(), blob.end(), import.begin());
  const auto imported = loop.mailbox().try_post({core::ControlLoop::kImportState, 0, import});
  ASSERT_TRUE(imported);
  run_ticks(250 * 5, 250 * 4);  // 2 more cycles, or what the disarm leaves of them
  const auto import_done = loop.mailbox().try_collect(*imported);
  ASSERT_TRUE(import_done);
  EXPECT_EQ(import_done->status, 0);
  EXPECT_EQ(test::allocations_on_marked_threads() - before, 0u);

  // The run did what it should: cycles were recorded and the parameter change was applied.
  std::size_t cycles = 0;
  loop.cycles().drain([&](const core::CycleRecord&) { ++cycles; });
  EXPECT_GE(cycles, 3u);
  EXPECT_EQ(loop.counters().non_finite_faults, 1u);
  EXPECT_EQ(loop.drives(), hal::Drives::kArmed);
  EXPECT_TRUE(loop.motion_running()) << "started again after the disarm";
  EXPECT_EQ(fam.params_acknowledged().generation, 1u);
  // The FAM measured its delay (over the settle and cycle 0) and the supervisor read it, on the
  // RT thread, inside the count above; the import after it started a new measurement.
  EXPECT_GE(loop.supervisor().delay_estimate(0).estimates, 1u);
  // ... and every tick was timed, over its budget.
  const core::StageSummary tick = loop.stage_timing().stage(core::Stage::kTick);
  EXPECT_EQ(tick.samples, loop.counters().ticks);
  EXPECT_EQ(tick.over_budget, tick.samples);
  EXPECT_GT(loop.stage_timing().controller(0).over_budget, 0u);
  loop.shut_down();
}

// The learning supervisor's decisions are events pushed from the RT thread: the warm-up's end, a
// guard trip when the knee's reading jumps by 17 degrees for a few ticks, and the guard's resume
// after the next clean cycle.
TEST(ControlLoopAllocation, SupervisorEventsAllocateNothing) {
  app::Assembly assembly = armed_mock_crouch();
  test::FaultyBackend backend(*assembly.backend, 0);
  core::ControlLoop loop(backend, std::move(assembly.stacks), std::move(assembly.trajectory),
                         core::ControlLoop::Options{});
  loop.prepare();
  const std::size_t before = test::allocations_on_marked_threads();
  std::thread rt([&loop, &backend] {
    test::count_allocations_on_this_thread();
    for (int tick = 0; tick < 250 * 10; ++tick) {
      backend.pushed = tick >= 250 * 4 && tick < 250 * 4 + 10 ? 0.3 : 0.0;
      loop.tick();
    }
  });
  rt.join();
  EXPECT_EQ(test::allocations_on_marked_threads() - before, 0u);

  std::vector<core::SupervisorEventKind> kinds;
  loop.supervisor().events().drain([&](const core::SupervisorEvent& event) {
    kinds.push_back(event.kind);
    EXPECT_GT(event.tick, 0u);
  });
  using Kind = core::SupervisorEventKind;
  // The knee's FAM measured its delay over the settle and cycle 0: told at cycle 1's end.
  EXPECT_EQ(kinds, (std::vector{Kind::kWarmupEnded, Kind::kGuardTrippedError, Kind::kDelayEstimated,
                                Kind::kGuardResumed}));
  EXPECT_EQ(loop.supervisor().counters().events_dropped, 0u);
  loop.shut_down();
}

// The simulated GuRoo with its feet's load cells: the loop reads them into its frame, carries them
// in every telemetry row and estimates the balance from them (through the URDF's chains of
// config/hal/guroo.yaml's hal.urdf), allocating nothing.
TEST(ControlLoopAllocation, TheFeetAllocateNothing) {
  app::Assembly assembly = assemble("config/experiments/crouch-fam.yaml");
  ASSERT_EQ(assembly.backend->feet().size(), 2u);
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*assembly.backend, why)) << why;
  core::ControlLoop loop(*assembly.backend, std::move(assembly.stacks),
                         std::move(assembly.trajectory), core::ControlLoop::Options{});
  ASSERT_TRUE(assembly.balance);
  loop.attach_balance(std::move(assembly.balance));
  loop.prepare();
  const std::size_t before = test::allocations_on_marked_threads();
  std::thread rt([&] {
    test::count_allocations_on_this_thread();
    for (int tick = 0; tick < 250; ++tick) loop.tick();
  });
  rt.join();
  EXPECT_EQ(test::allocations_on_marked_threads() - before, 0u);
  double last_total = 0;
  std::size_t rows = 0;
  std::size_t balanced = 0;
  loop.telemetry().drain([&](const core::TelemetryRow& row) {
    ASSERT_EQ(row.foot_count, 2u);
    last_total = 0;
    for (std::size_t f = 0; f < 2; ++f) {
      EXPECT_TRUE(row.feet[f].valid);
      for (std::size_t c = 0; c < 4; ++c) last_total += row.feet[f].force[c];
    }
    if (row.balance_valid) {
      ++balanced;
      EXPECT_GT(row.margin, 0.02) << "standing: the centre of pressure well inside both soles";
      EXPECT_GE(row.support_count, 4u) << "the live view's support polygon: both soles' hull";
    }
    EXPECT_FALSE(row.walking) << "a crouch has no gait plan";
    ++rows;
  });
  EXPECT_EQ(rows, 50u);
  EXPECT_GE(balanced, 49u) << "all but the first, read before the plant's first step";
  EXPECT_GT(last_total, 300.0) << "GuRoo's 340 N on its feet";
  loop.shut_down();
}

// The gait (config/guroo-gait.yaml) on the simulated GuRoo: its lead-in table, its stride's
// interpolant, the planned ZMP and the stabiliser's shift through the legs' Jacobian (its DCM
// term on: the body's centre of mass every tick), from the
// settle through the lead-in into the first stride, then a stop through the stop steps into the
// hold (its integral on the ankles) and a restart into the lead-in, allocating nothing.
TEST(ControlLoopAllocation, TheGaitAndItsStabiliserAllocateNothing) {
  app::Assembly assembly = assemble("config/guroo-gait.yaml");
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*assembly.backend, why)) << why;
  core::ControlLoop::Options options;
  options.stabiliser = assembly.stabiliser;
  options.stabiliser.dcm_gain = 4;  // its centre of mass measured and differenced too
  core::ControlLoop loop(*assembly.backend, std::move(assembly.stacks),
                         std::move(assembly.trajectory), options);
  ASSERT_TRUE(assembly.balance);
  loop.attach_balance(std::move(assembly.balance));
  loop.prepare();
  const std::size_t before = test::allocations_on_marked_threads();
  bool stride_began = false, held = false;
  std::uint64_t held_corrected = 0;
  std::thread rt([&] {
    test::count_allocations_on_this_thread();
    while (loop.time() < 2.0 + 3.87 + 0.5) loop.tick();  // settle, lead-in, into the stride
    stride_began = loop.motion_running();
    loop.request_motion(false);  // the stride's end, the stop steps (2.27 s), the hold
    while (loop.time() < 2.0 + 3.87 + 1.4 + 2.27 + 0.5) loop.tick();
    held = !loop.motion_running();
    held_corrected = loop.stabiliser_counters().corrected_ticks;
    // The hold's integral on the ankles; the start waits for the hold's 2 s, then the lead-in
    // again with that correction fading.
    loop.request_motion(true);
    while (loop.time() < 2.0 + 3.87 + 1.4 + 2.27 + 3.0) loop.tick();
  });
  rt.join();
  EXPECT_EQ(test::allocations_on_marked_threads() - before, 0u);
  EXPECT_TRUE(stride_began) << "the stride has begun";
  EXPECT_TRUE(held) << "the stop steps end in the hold";
  EXPECT_GT(loop.stabiliser_counters().corrected_ticks, 200u) << "the stabiliser acted";
  EXPECT_GT(loop.stabiliser_counters().dcm_ticks, 200u) << "and its DCM term";
  // From 2 s into the hold (9.54 s + 2 s) to 12.54 s: the restart's lead-in, stabilised.
  EXPECT_NEAR(static_cast<double>(loop.stabiliser_counters().corrected_ticks - held_corrected),
              50.0, 2.0)
      << "the restart's lead-in began 2 s into the hold";
  double last_step = 0;  // the plan the rows carry to the live view, its steps counting up
  loop.telemetry().drain([&](const core::TelemetryRow& row) {
    if (row.walking) last_step = std::max(last_step, row.plan.step);
  });
  EXPECT_GE(last_step, 3.0) << "the lead-in's steps and the stride's first";
  loop.shut_down();
}

// The CAN host on the RT path too (the can_sim backend over the mock plant), through the faults
// it handles on that path: refused readings (logged as events), duplicated and early statuses,
// a bus-off and its recovery.
TEST(ControlLoopAllocation, TheCanHostAllocatesNothingThroughItsFaults) {
  const auto config = std::filesystem::temp_directory_path() /
                      ("jointd-alloc-can-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(config) << "include: "
                        << (std::filesystem::path(JOINTD_SOURCE_DIR) /
                            "tests/daemon/configs/mock_crouch.yaml")
                               .string()
                        << "\nhal: {backend: can_sim, can_sim: {inner: mock}}\n";
  app::RunOptions options;
  options.config = config;
  options.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
  app::Assembly assembly = app::assemble(options, app::backend_registry());
  std::filesystem::remove(config);
  auto& can = dynamic_cast<can_board_sim::CanSimBackend&>(*assembly.backend);
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*assembly.backend, why)) << why;
  core::ControlLoop loop(*assembly.backend, std::move(assembly.stacks),
                         std::move(assembly.trajectory), core::ControlLoop::Options{});
  loop.prepare();
  using can_board_sim::Fault;
  using can_board_sim::FaultKind;
  const std::size_t before = test::allocations_on_marked_threads();
  std::thread rt([&] {
    test::count_allocations_on_this_thread();
    for (int tick = 0; tick < 250 * 4; ++tick) {
      if (tick == 300) can.boards().inject(Fault{FaultKind::kNoReading, 0, 20, 1, 0, 0, 0});
      if (tick == 400) can.boards().inject(Fault{FaultKind::kWrongReading, 0, 20, 1, 0, 1, 5.0});
      if (tick == 500) can.boards().inject(Fault{FaultKind::kDuplicateStatus, 1, 20});
      if (tick == 600) can.boards().inject(Fault{FaultKind::kEarlyStatus, 0, 20});
      if (tick == 700) can.boards().inject(Fault{FaultKind::kBusOffQuiet, 0, 10});
      loop.tick();
    }
  });
  rt.join();
  EXPECT_EQ(test::allocations_on_marked_threads() - before, 0u);
  const socketcan::HostCounters counters = can.counters();
  EXPECT_GT(counters.missing_readings, 0u);
  EXPECT_GT(counters.out_of_range_readings, 0u);
  EXPECT_GT(counters.duplicate_replies, 0u);
  EXPECT_GT(counters.late_replies, 0u);
  EXPECT_EQ(counters.recoveries, 1u) << "the bus-off, and back";
  loop.shut_down();
}

// GuRoo's soles: four cells at the corners, as config/guroo.urdf's contact spheres.
hal::FootInfo sole(const std::string& link) {
  hal::FootInfo foot{link, link, 4, {}, 1000};
  foot.cell_position[0] = {0.11, 0.04, -0.07};
  foot.cell_position[1] = {0.11, -0.04, -0.07};
  foot.cell_position[2] = {-0.05, 0.04, -0.07};
  foot.cell_position[3] = {-0.05, -0.04, -0.07};
  return foot;
}

// The balance estimate every tick (the feet through the URDF's chains in KDL, the support
// polygon, the cycle's balance) and the balance guard holding the learners when the centre of
// pressure runs to the toes: a FAM roll-back from the RT thread, and the supervisor's slow-down
// (the hold sends the learner to its slowest; the shrink before it would halve it).
TEST(ControlLoopAllocation, TheBalanceEstimateAndItsGuardAllocateNothing) {
  app::Assembly assembly = assemble("tests/daemon/configs/mock_crouch_slowed.yaml");
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*assembly.backend, why)) << why;
  test::FaultyBackend backend(*assembly.backend, 0, {sole("l_foot"), sole("r_foot")});
  balance::BalanceSettings balance;
  balance.urdf = std::filesystem::path(JOINTD_SOURCE_DIR) / "config/guroo.urdf";
  core::ControlLoop::Options options;
  options.supervisor = assembly.supervisor;
  core::ControlLoop loop(backend, std::move(assembly.stacks), std::move(assembly.trajectory),
                         options);
  loop.attach_balance(app::balance_estimator(balance, backend));
  loop.prepare();
  const std::size_t before = test::allocations_on_marked_threads();
  std::thread rt([&] {
    test::count_allocations_on_this_thread();
    // Cycles of 2 s from 0.5 s; in the third (4.5-6.5 s) the load runs to the toes in 0.4 s.
    for (int tick = 0; tick < 250 * 7; ++tick) {
      if (tick >= 250 * 5 && tick < 250 * 5 + 100) backend.toe_share += 0.45 / 100;
      loop.tick();
    }
  });
  rt.join();
  EXPECT_EQ(test::allocations_on_marked_threads() - before, 0u);
  EXPECT_EQ(loop.balance_guard_counters().fall_holds, 1u);
  EXPECT_TRUE(loop.supervisor().balance_held());
  EXPECT_EQ(loop.supervisor().slowdown(0), 4u) << "the knee's FAM, at 1/16 of its rate";
  std::vector<core::CycleRecord> cycles;
  loop.cycles().drain([&](const core::CycleRecord& record) { cycles.push_back(record); });
  ASSERT_GE(cycles.size(), 3u);
  EXPECT_GT(cycles[0].balance.measured_s, 1.9);
  EXPECT_LT(cycles[2].balance.min_margin, cycles[1].balance.min_margin - 0.05);
  loop.shut_down();
}

// The trajectory along each shape of docs/motions.md ("Shapes"), mock_crouch.yaml's robot
// otherwise: settle and two cycles without an allocation.
TEST(ControlLoopAllocation, TheShapesAllocateNothing) {
  const std::filesystem::path folder = std::filesystem::temp_directory_path();
  const std::string id = std::to_string(::getpid());
  for (const std::string shape :
       {"raised_cosine\njoints: {knee: {rest_deg: 10, amplitude_deg: 35}}",
        "two_harmonics\njoints: {knee: {rest_deg: 30, first_deg: 10, second_deg: 3, shift: "
        "0.5}}"}) {
    const auto motion = folder / ("jointd-alloc-shape-" + id + ".yaml");
    const auto config = folder / ("jointd-alloc-shape-config-" + id + ".yaml");
    std::ofstream(motion) << "period_s: 2\nshape: " << shape << "\n";
    std::ofstream(config) << "include: "
                          << (std::filesystem::path(JOINTD_SOURCE_DIR) /
                              "tests/daemon/configs/mock_crouch.yaml")
                                 .string()
                          << "\nmotion: {motions: {crouch: {file: " << motion.string() << "}}}\n";
    app::RunOptions options;
    options.config = config;
    options.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
    app::Assembly assembly = app::assemble(options, app::backend_registry());
    std::filesystem::remove(config);
    std::filesystem::remove(motion);
    std::string why;
    ASSERT_TRUE(jointd::hal::arm_now(*assembly.backend, why)) << why;
    core::ControlLoop loop(*assembly.backend, std::move(assembly.stacks),
                           std::move(assembly.trajectory), core::ControlLoop::Options{});
    loop.prepare();
    const std::size_t before = test::allocations_on_marked_threads();
    std::thread rt([&loop] {
      test::count_allocations_on_this_thread();
      for (int tick = 0; tick < 250 * 5; ++tick) loop.tick();  // settle + 2 cycles of 2 s
    });
    rt.join();
    EXPECT_EQ(test::allocations_on_marked_threads() - before, 0u) << shape;
    std::size_t cycles = 0;
    loop.cycles().drain([&](const core::CycleRecord&) { ++cycles; });
    EXPECT_GE(cycles, 2u) << shape;
    loop.shut_down();
  }
}

// A switch of motion swaps every learner's table on the RT thread (core/motion_tables) and hands
// the correction over (core/correction_handover): both without allocating, as are the mailbox's
// export and import of the table of the motion that does not run.
TEST(ControlLoopAllocation, ASwitchOfMotionAndTheTablesOfAnotherMotionAllocateNothing) {
  const std::filesystem::path source = JOINTD_SOURCE_DIR;
  const auto config = std::filesystem::temp_directory_path() /
                      ("jointd-alloc-switch-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(config) << "include: "
                        << (source / "tests/daemon/configs/mock_crouch.yaml").string()
                        << "\nmotion: {motions: {slow: {file: "
                        << (source / "tests/daemon/configs/mock_crouch_motion.yaml").string()
                        << ", period_s: 3}}, run: crouch}\n";
  app::RunOptions options;
  options.config = config;
  options.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
  app::Assembly assembly = app::assemble(options, app::backend_registry());
  std::filesystem::remove(config);
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*assembly.backend, why)) << why;
  core::ControlLoop loop(*assembly.backend, std::move(assembly.stacks),
                         std::move(assembly.trajectory), core::ControlLoop::Options{});
  loop.prepare();
  ASSERT_EQ(loop.trajectory().motion_count(), 2u);
  core::ControllerInstance& fam = *loop.joints()[0].trajectory_stages.at(0);
  std::vector<std::byte> blob(fam.learner()->state_size(fam.handle()));
  std::vector<std::byte> import(blob.size() + core::ControlLoop::kErrorTextSize);
  const auto run_ticks = [&loop](int count, std::size_t switch_to) {
    std::thread rt([&loop, count, switch_to] {
      test::count_allocations_on_this_thread();
      loop.request_motion_start(switch_to);
      for (int tick = 0; tick < count; ++tick) loop.tick();
    });
    rt.join();
  };
  const std::size_t before = test::allocations_on_marked_threads();
  run_ticks(250 * 5, 1);  // settle, a cycle of 2 s, the blend into `slow`, its cycles
  EXPECT_EQ(loop.current_motion(), 1u);
  const auto exported = loop.mailbox().try_post(
      {core::ControlLoop::kExportState, core::ControlLoop::table_target(0, 0, 0), blob});
  ASSERT_TRUE(exported);
  run_ticks(250 * 5, 0);  // and back
  EXPECT_EQ(loop.current_motion(), 0u);
  const auto export_done = loop.mailbox().try_collect(*exported);
  ASSERT_TRUE(export_done);
  EXPECT_EQ(export_done->status, 0);
  std::copy(blob.begin(), blob.end(), import.begin());
  const auto imported = loop.mailbox().try_post(
      {core::ControlLoop::kImportState, core::ControlLoop::table_target(0, 0, 1), import});
  ASSERT_TRUE(imported);
  run_ticks(10, 0);
  const auto import_done = loop.mailbox().try_collect(*imported);
  ASSERT_TRUE(import_done);
  EXPECT_EQ(import_done->status, 0) << "the crouch's table is one of the same learner";
  EXPECT_EQ(test::allocations_on_marked_threads() - before, 0u);
  loop.shut_down();
}

// The stream mode on the RT path (core/streamed_setpoints): a stream entered from the held motion,
// samples taken from the triple buffer, the hold after the timeout, the stop, and the motion
// started again from the streamed posture.
TEST(ControlLoopAllocation, StreamedSetpointsAllocateNothing) {
  app::Assembly assembly = armed_mock_crouch();
  ASSERT_TRUE(assembly.backend);
  core::ControlLoop::Options loop_options;
  loop_options.stream = assembly.stream;
  core::ControlLoop loop(*assembly.backend, std::move(assembly.stacks),
                         std::move(assembly.trajectory), loop_options);
  loop.prepare();
  const auto run_ticks = [&loop](int count) {
    std::thread rt([&loop, count] {
      test::count_allocations_on_this_thread();
      for (int tick = 0; tick < count; ++tick) loop.tick();
    });
    rt.join();
  };
  core::StreamedSetpoints& stream = loop.stream();
  const std::size_t before = test::allocations_on_marked_threads();
  run_ticks(250 * 1);  // settle, into the first cycle
  loop.request_motion(false);
  run_ticks(250 * 2);  // the cycle ends, the motion holds
  const std::uint64_t session = stream.request(true);
  run_ticks(5);
  ASSERT_EQ(stream.status().state, core::StreamState::kStreaming);
  core::StreamFrame frame;
  frame.session = session;
  frame.named = 0b11;
  frame.position[0] = stream.status().entry[0];
  for (int sample = 0; sample < 50; ++sample) {
    frame.position[0] += 0.01;
    frame.velocity[0] = 0.5;
    stream.publish(frame);
    run_ticks(5);
  }
  run_ticks(250);  // quiet: the hold
  EXPECT_EQ(stream.status().state, core::StreamState::kHolding);
  stream.request(false);
  run_ticks(5);
  loop.request_motion(true);
  run_ticks(250);
  EXPECT_EQ(test::allocations_on_marked_threads() - before, 0u);
  EXPECT_EQ(stream.counters().samples, 50u);
  EXPECT_EQ(stream.counters().holds, 1u);
  EXPECT_EQ(stream.status().end, core::StreamEnd::kStopped);
  loop.shut_down();
}

}  // namespace
}  // namespace jointd
