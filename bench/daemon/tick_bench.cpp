// CPU time of one 250 Hz tick of the daemon for GuRoo's 21 joints, physics excluded (the mock
// backend): HAL read/write, every fifth tick the trajectory and FAM on six joints, PI on fifteen,
// supervisor, cycle statistics and telemetry rows. Also the 50 Hz trajectory tick alone.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "app/daemon_app.hpp"
#include "backends.hpp"

namespace {

struct Rig {
  Rig() {
    jointd::app::RunOptions options;
    options.config = std::filesystem::path(JOINTD_SOURCE_DIR) / "bench/daemon/guroo_mock.yaml";
    options.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
    assembly = jointd::app::assemble(options, jointd::app::backend_registry());
    std::string why;
    assembly.backend->arm(why);
    loop.emplace(*assembly.backend, std::move(assembly.stacks), std::move(assembly.trajectory),
                 jointd::core::ControlLoop::Options{});
    loop->prepare();
    // Past the settle phase, into the cyclic motion where FAM learns.
    for (int i = 0; i < 250 * 3; ++i) tick();
  }
  void tick() {
    loop->tick();
    loop->telemetry().drain([](const auto&) {});
    loop->cycles().drain([](const auto&) {});
  }
  jointd::app::Assembly assembly;
  std::optional<jointd::core::ControlLoop> loop;
};

void BM_Tick21Joints(benchmark::State& state) {
  Rig rig;
  for (auto _ : state) rig.tick();
  state.counters["joints"] = static_cast<double>(rig.loop->joints().size());
}
BENCHMARK(BM_Tick21Joints);

// Five ticks: four joint-loop ticks and one with the trajectory task; per-iteration time / 5 is
// the mean tick, the difference to four plain ticks the trajectory task.
void BM_FiveTicks21Joints(benchmark::State& state) {
  Rig rig;
  for (auto _ : state) {
    for (int i = 0; i < 5; ++i) rig.tick();
  }
}
BENCHMARK(BM_FiveTicks21Joints);

}  // namespace

BENCHMARK_MAIN();
