// Runs of the delayed-joint plant (tests/support/delayed_joint_plant.hpp) under a learning
// controller, and the plant's measured frequency response: shared by the ILC plant tests and the
// sweep that produces the figures of docs/ilc.md (bench/ilc/ilc_plant_sweep.cpp).
#pragma once

#include <algorithm>
#include <cmath>
#include <complex>
#include <cstddef>
#include <cstdint>
#include <numbers>
#include <numeric>
#include <vector>

#include "delayed_joint_plant.hpp"
#include "ilc.hpp"

namespace jointd::ilc::runs {

using Plant = test::DelayedJointPlant;
inline constexpr int kCycles = 60;

struct Tick {
  std::size_t index;  // since the start
  double phase;
  std::uint64_t cycle;
  double period_ticks;
  double desired;
  double measured;
};

// Per-cycle RMS tracking error (rad) of the plant under `controller` (Tick -> correction). Phase
// and cycle come from the tick count, as the daemon's trajectory gives them.
template <class Controller>
std::vector<double> cycle_rms(std::size_t plant_delay, int cycles, Controller&& controller) {
  Plant::Config config;
  config.delay_ticks = plant_delay;
  Plant plant(config);
  const std::size_t ticks = plant.ticks_per_cycle();
  std::vector<double> rms;
  for (std::size_t t = 0; t < cycles * ticks; ++t) {
    const Tick tick{t,
                    double(t % ticks) / ticks,
                    t / ticks,
                    double(ticks),
                    plant.desired(plant.time),
                    plant.position};
    if (t % ticks == 0) rms.push_back(0);
    rms.back() += (tick.desired - tick.measured) * (tick.desired - tick.measured);
    plant.step(controller(tick));
  }
  for (double& r : rms) r = std::sqrt(r / ticks);
  return rms;
}

inline Settings with(std::uint32_t harmonics, std::uint32_t lead_ticks) {
  Settings s;
  s.harmonics = harmonics;
  s.lead_ticks = lead_ticks;
  return s;
}

// The ILC learner as the plant's controller, period in ticks from the plant.
struct IlcController {
  explicit IlcController(const Settings& settings, std::uint32_t nodes = 72) : learner(nodes) {
    learner.set(settings);
  }
  double operator()(const Tick& t) {
    Learner::Inputs in;
    in.phase = t.phase;
    in.position_desired = t.desired;
    in.position_measured = t.measured;
    in.period_ticks = t.period_ticks;
    in.cycle = t.cycle;
    in.moving = true;
    return learner.step(in);
  }
  Learner learner;
};

inline std::vector<double> ilc_rms(std::size_t plant_delay, const Settings& settings,
                                   int cycles = kCycles, std::uint32_t nodes = 72) {
  return cycle_rms(plant_delay, cycles, IlcController(settings, nodes));
}

inline double mean_of_last(const std::vector<double>& v, std::size_t n) {
  return std::accumulate(v.end() - n, v.end(), 0.0) / n;
}
inline double best(const std::vector<double>& v) {
  return *std::min_element(v.begin(), v.end());
}

// The plant's steady-state response at harmonic k of its cycle to a correction of that harmonic,
// with the load off: G_k = (position phasor) / (correction phasor).
inline std::complex<double> harmonic_response(std::size_t plant_delay, std::uint32_t k) {
  Plant::Config config;
  config.delay_ticks = plant_delay;
  config.amplitude = 0;
  config.load_amplitude = 0;
  config.load_offset = 0;
  Plant plant(config);
  const std::size_t ticks = plant.ticks_per_cycle();
  const double w = 2 * std::numbers::pi * k / ticks;  // rad per tick
  const double amplitude = 0.01;
  std::complex<double> sum = 0;
  for (std::size_t t = 0; t < 20 * ticks; ++t) {
    plant.step(amplitude * std::cos(w * t));
    if (t >= 10 * ticks) sum += plant.position * std::exp(std::complex<double>(0, -w * (t + 1)));
  }
  const double input_phasor = k == 0 ? amplitude : amplitude / 2;
  return sum / double(10 * ticks) / input_phasor;
}

// The phase lag of G_k in degrees, 0..360 (it grows with k past 180 on a delayed plant).
inline double lag_degrees(std::complex<double> g) {
  const double lag = -std::arg(g) * 180 / std::numbers::pi;
  return lag < -1e-9 ? lag + 360 : std::abs(lag);
}

// Harmonic k of the error shrinks per cycle by |1 - L G_k e^{j k w lead}|: the ILC with a band
// 0..H converges when every harmonic of the band has a factor below 1.
inline double contraction(std::size_t plant_delay, std::uint32_t k, std::uint32_t lead_ticks,
                          double gain = Settings{}.learning_gain) {
  const double ticks = static_cast<double>(Plant(Plant::Config{}).ticks_per_cycle());
  const double w = 2 * std::numbers::pi * k / ticks;
  const std::complex<double> lead = std::exp(std::complex<double>(0, w * lead_ticks));
  return std::abs(1.0 - gain * harmonic_response(plant_delay, k) * lead);
}

}  // namespace jointd::ilc::runs
