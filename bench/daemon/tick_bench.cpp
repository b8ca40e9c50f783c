// CPU time of one 250 Hz tick of the daemon for GuRoo's 21 joints, physics excluded (the mock
// backend): HAL read/write, every fifth tick the trajectory and FAM on six joints, PI on fifteen,
// supervisor, cycle statistics and telemetry rows. Also the 50 Hz trajectory tick alone, and what
// the stage timing (core/stage_timing.hpp) costs: the same tick with it on and off in one run.
#include <benchmark/benchmark.h>
#include <time.h>

#include <filesystem>
#include <optional>
#include <string>

#include "app/daemon_app.hpp"
#include "backends.hpp"

namespace {

constexpr const char* kMockGuroo = "bench/daemon/guroo_mock.yaml";
// GuRoo on Simbody, the experiments' crouch with FAM: the same tick with the plant's step in it.
constexpr const char* kSimGuroo = "config/experiments/crouch-fam.yaml";

struct Rig {
  explicit Rig(const char* config = kMockGuroo, bool timed = true) {
    jointd::app::RunOptions options;
    options.config = std::filesystem::path(JOINTD_SOURCE_DIR) / config;
    options.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
    assembly = jointd::app::assemble(options, jointd::app::backend_registry());
    std::string why;
    jointd::hal::arm_now(*assembly.backend, why);
    jointd::core::ControlLoop::Options loop_options;
    loop_options.stage_timing.enabled = timed;
    loop.emplace(*assembly.backend, std::move(assembly.stacks), std::move(assembly.trajectory),
                 loop_options);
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

double thread_cpu_ns() {
  timespec now{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &now);
  return static_cast<double>(now.tv_sec) * 1e9 + static_cast<double>(now.tv_nsec);
}

// The stage timing's cost: two loops of the same robot, one timed and one not, run in turns of
// 250 ticks (a second of the loop) so that the machine's load falls on both alike. Reports each
// one's CPU time per tick and their ratio.
void stage_timing_overhead(benchmark::State& state, const char* config) {
  Rig timed(config, true);
  Rig untimed(config, false);
  constexpr int kTurn = 250;
  double timed_ns = 0, untimed_ns = 0, ticks = 0;
  for (auto _ : state) {
    const double start = thread_cpu_ns();
    for (int i = 0; i < kTurn; ++i) timed.tick();
    const double middle = thread_cpu_ns();
    for (int i = 0; i < kTurn; ++i) untimed.tick();
    timed_ns += middle - start;
    untimed_ns += thread_cpu_ns() - middle;
    ticks += kTurn;
  }
  state.counters["timed_ns"] = timed_ns / ticks;
  state.counters["untimed_ns"] = untimed_ns / ticks;
  state.counters["overhead_ns"] = (timed_ns - untimed_ns) / ticks;
  state.counters["ratio"] = timed_ns / untimed_ns;
}

void BM_StageTimingOverheadMock(benchmark::State& state) {
  stage_timing_overhead(state, kMockGuroo);
}
BENCHMARK(BM_StageTimingOverheadMock);

void BM_StageTimingOverheadSim(benchmark::State& state) {
  stage_timing_overhead(state, kSimGuroo);
}
BENCHMARK(BM_StageTimingOverheadSim)->Iterations(20);

}  // namespace

BENCHMARK_MAIN();
