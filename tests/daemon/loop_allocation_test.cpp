// After activation the RT thread allocates nothing: the whole 250 Hz tick — HAL read and write,
// trajectory (a motion file's periodic interpolant, tests/daemon/configs/mock_crouch_motion.yaml),
// FAM and PI through the plugin ABI, parameter hand-off, cycle statistics and telemetry rows, a
// learned table's export and import through the mailbox, a NaN reading and its fault report,
// disarming, arming and starting the waiting motion, and the stream mode of set-points from outside
// — runs under the counting allocator for several motion cycles.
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

// The mock crouch assembled, its drives armed; no backend when they did not arm.
app::Assembly armed_mock_crouch() {
  app::RunOptions options;
  options.config =
      std::filesystem::path(JOINTD_SOURCE_DIR) / "tests/daemon/configs/mock_crouch.yaml";
  options.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
  app::Assembly assembly = app::assemble(options, app::backend_registry());
  std::string why;
  if (!assembly.backend->arm(why)) {
    ADD_FAILURE() << why;
    assembly.backend.reset();
  }
  return assembly;
}

TEST(ControlLoopAllocation, RtThreadAllocatesNothingAfterActivation) {
  app::Assembly assembly = armed_mock_crouch();
  ASSERT_TRUE(assembly.backend);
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
