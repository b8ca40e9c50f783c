// After activation the RT thread allocates nothing: the whole 250 Hz tick — HAL read and write,
// trajectory, FAM and PI through the plugin ABI, parameter hand-off, cycle statistics and
// telemetry rows, a NaN reading and its fault report, disarming, arming and starting the waiting
// motion — runs under the counting allocator for several motion cycles.
#include <gtest/gtest.h>

#include <filesystem>
#include <thread>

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
  const std::size_t before = test::allocations_on_marked_threads();
  std::thread rt([&] {
    test::count_allocations_on_this_thread();
    for (int tick = 0; tick < 250 * 9; ++tick) {  // settle + 4 cycles of 2 s, or what is left
      if (tick == 250 * 3) backend.not_a_number = true;
      if (tick == 250 * 3 + 50) backend.not_a_number = false;
      if (tick == 250 * 5) loop.request_drives(false);
      if (tick == 250 * 5 + 50) loop.request_drives(true);
      if (tick == 250 * 5 + 100) loop.request_motion(true);
      loop.tick();
    }
  });
  rt.join();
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

}  // namespace
}  // namespace jointd
