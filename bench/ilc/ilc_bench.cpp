// ILC cost per joint: a trajectory tick inside a cycle (sensor queue, accumulate the error at two
// nodes, evaluate), the once-per-cycle update u <- clamp(Q(u + L e(phi + lead))) at N = 72 for
// several bands, and a tick averaged over an 8 s cycle (400 ticks) with its update included.
#include <benchmark/benchmark.h>

#include <cmath>
#include <numbers>
#include <vector>

#include "ilc.hpp"

namespace {

using jointd::ilc::Learner;
using jointd::ilc::Settings;

constexpr std::uint32_t kNodes = 72;
constexpr std::size_t kTicksPerCycle = 400;

Learner make_learner(std::uint32_t harmonics) {
  Learner learner(kNodes);
  Settings s;
  s.harmonics = harmonics;
  learner.set(s);
  for (std::uint32_t n = 0; n < kNodes; ++n) {
    learner.table()[n] = 0.01 * std::sin(2 * std::numbers::pi * n / kNodes);
  }
  return learner;
}

// One cycle of inputs, made before timing so that the trigonometry of the test signal is not
// measured.
std::vector<Learner::Inputs> one_cycle() {
  std::vector<Learner::Inputs> cycle(kTicksPerCycle);
  for (std::size_t t = 0; t < kTicksPerCycle; ++t) {
    Learner::Inputs& in = cycle[t];
    in.phase = double(t) / kTicksPerCycle;
    in.position_desired = 0.3 * std::sin(2 * std::numbers::pi * in.phase);
    in.position_measured = in.position_desired - 0.02 * std::cos(2 * std::numbers::pi * in.phase);
    in.period_ticks = kTicksPerCycle;
    in.moving = true;
  }
  return cycle;
}

void BM_IlcTickInsideACycle(benchmark::State& state) {
  Learner learner = make_learner(2);
  const std::vector<Learner::Inputs> cycle = one_cycle();
  // Past the first cycle, so that the tick accumulates its error; the index then stays put, so
  // no tick is a boundary.
  for (std::uint64_t c = 0; c < 2; ++c) {
    for (Learner::Inputs in : cycle) {
      in.cycle = c;
      learner.step(in);
    }
  }
  std::size_t tick = 0;
  for (auto _ : state) {
    Learner::Inputs in = cycle[tick++ % kTicksPerCycle];
    in.cycle = 2;
    benchmark::DoNotOptimize(learner.step(in));
  }
}
BENCHMARK(BM_IlcTickInsideACycle);

void BM_IlcCycleUpdate(benchmark::State& state) {
  Learner learner = make_learner(static_cast<std::uint32_t>(state.range(0)));
  std::vector<double> errors(kNodes);
  for (std::uint32_t n = 0; n < kNodes; ++n) {
    errors[n] = 1e-6 * std::cos(2 * std::numbers::pi * 3 * n / kNodes);
  }
  for (auto _ : state) {
    learner.learn(errors, 0.03);
    benchmark::DoNotOptimize(learner.table().data());
  }
}
BENCHMARK(BM_IlcCycleUpdate)->ArgName("harmonics")->Arg(0)->Arg(2)->Arg(4)->Arg(8);

void BM_IlcTickAveragedOverACycle(benchmark::State& state) {
  Learner learner = make_learner(2);
  const std::vector<Learner::Inputs> cycle = one_cycle();
  std::size_t tick = 0;
  for (auto _ : state) {
    Learner::Inputs in = cycle[tick % kTicksPerCycle];
    in.cycle = tick++ / kTicksPerCycle;
    benchmark::DoNotOptimize(learner.step(in));
  }
  state.counters["updates"] = static_cast<double>(learner.counters().updates);
}
BENCHMARK(BM_IlcTickAveragedOverACycle);

}  // namespace

BENCHMARK_MAIN();
