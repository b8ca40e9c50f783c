// After activation the RT thread allocates nothing: the whole 250 Hz tick — HAL read and write,
// trajectory (a motion file's periodic interpolant, tests/daemon/configs/mock_crouch_motion.yaml),
// FAM and PI through the plugin ABI, parameter hand-off, cycle statistics and telemetry rows, a
// learned table's export and import through the mailbox, a NaN reading and its fault report,
// disarming, arming and starting the waiting motion — runs under the counting allocator for several
// motion cycles.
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

TEST(ControlLoopAllocation, RtThreadAllocatesNothingAfterActivation) {
  app::RunOptions options;
  options.config =
      std::filesystem::path(JOINTD_SOURCE_DIR) / "tests/daemon/configs/mock_crouch.yaml";
  options.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
  app::Assembly assembly = app::assemble(options, app::backend_registry());
  std::string why;
  ASSERT_TRUE(assembly.backend->arm(why)) << why;
  test::FaultyBackend backend(*assembly.backend, 0);
  core::ControlLoop loop(backend, std::move(assembly.stacks), std::move(assembly.trajectory),
                         core::ControlLoop::Options{});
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
  loop.shut_down();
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
  ASSERT_TRUE(assembly.backend->arm(why)) << why;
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
  ASSERT_TRUE(assembly.backend->arm(why)) << why;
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

}  // namespace
}  // namespace jointd
