// PI velocity loop cost per joint per 250 Hz tick: the control law alone (per anti-windup mode),
// and a whole joint as the RT thread runs it, through the loaded plugin's C entry point.
#include <benchmark/benchmark.h>

#include <array>
#include <cmath>
#include <cstddef>
#include <filesystem>
#include <vector>

#include "params.hpp"
#include "pi_loop.hpp"
#include "plugin_loader.hpp"

namespace {

using jointd::pi::AntiWindup;
using jointd::pi::PiLoop;
using jointd::pi::PiSettings;

constexpr double kPeriod = 0.004;
constexpr std::size_t kSamples = 1024;  // a power of two: the index wraps with a mask

// A joint tracking a sinusoidal velocity with a lagging measurement; the peaks saturate the
// output, so the anti-windup branches are exercised as well as the linear region.
struct Inputs {
  std::array<double, kSamples> setpoint{};
  std::array<double, kSamples> measured{};
  Inputs() {
    for (std::size_t i = 0; i < kSamples; ++i) {
      const double t = static_cast<double>(i) * kPeriod;
      setpoint[i] = 4.0 * std::sin(2.0 * t * 6.283185307179586);
      measured[i] = 3.0 * std::sin(2.0 * (t - 0.05) * 6.283185307179586);
    }
  }
};
const Inputs kInputs;

void BM_PiLoopStep(benchmark::State& state) {
  PiLoop loop(kPeriod, PiSettings{.kp = 10.0,
                                  .ki = 50.0,
                                  .output_limit = 24.0,
                                  .anti_windup = static_cast<AntiWindup>(state.range(0)),
                                  .tracking_gain = 20.0});
  std::size_t i = 0;
  for (auto _ : state) {
    benchmark::DoNotOptimize(loop.update(kInputs.setpoint[i], kInputs.measured[i]));
    i = (i + 1) & (kSamples - 1);
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_PiLoopStep)
    ->ArgName("anti_windup")
    ->Arg(static_cast<int>(AntiWindup::kBackCalculation))
    ->Arg(static_cast<int>(AntiWindup::kConditional))
    ->Arg(static_cast<int>(AntiWindup::kNone));

// Every joint of the robot (15 DC-motor joints) through the plugin's update, as the RT loop
// calls it: one indirect call per joint on the shared signal block.
void BM_PiPluginStep(benchmark::State& state) {
  const auto joints = static_cast<std::size_t>(state.range(0));
  const std::array dirs{std::filesystem::path(JOINTD_PLUGIN_BUILD_DIR)};
  const jointd::loader::ControllerPlugin plugin =
      jointd::loader::load_controller_plugin_by_name("pi", dirs);
  const jointd_controller_descriptor& d = plugin.descriptor();
  const std::vector<double> values = jointd::loader::default_param_values(d);
  const jointd_create_info info{"bench_joint", kPeriod};
  std::vector<void*> instances;
  for (std::size_t j = 0; j < joints; ++j) {
    void* self = d.create(&info);
    if (self == nullptr || d.configure(self, values.data(), nullptr, 0) != 0) {
      state.SkipWithError("pi plugin refused to start");
      return;
    }
    d.activate(self);
    instances.push_back(self);
  }
  std::vector<jointd_joint_signals> signals(joints);
  std::size_t i = 0;
  for (auto _ : state) {
    for (std::size_t j = 0; j < joints; ++j) {
      jointd_joint_signals& io = signals[j];
      io.velocity_setpoint = kInputs.setpoint[(i + j) & (kSamples - 1)];
      io.velocity_measured = kInputs.measured[(i + j) & (kSamples - 1)];
      d.update(instances[j], &io);
    }
    benchmark::DoNotOptimize(signals.data());
    benchmark::ClobberMemory();
    i = (i + 1) & (kSamples - 1);
  }
  state.SetItemsProcessed(state.iterations() * static_cast<std::int64_t>(joints));
  state.counters["ns_per_joint"] =
      benchmark::Counter(static_cast<double>(state.iterations() * joints),
                         benchmark::Counter::kIsRate | benchmark::Counter::kInvert);
  for (void* self : instances) {
    d.deactivate(self);
    d.destroy(self);
  }
}
BENCHMARK(BM_PiPluginStep)->ArgName("joints")->Arg(1)->Arg(15);

}  // namespace

BENCHMARK_MAIN();
