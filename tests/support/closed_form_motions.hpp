// The crouch and the stepping gait as the closed forms they were written as before motion files
// (config/motions/): the oracle the keyframed motions are measured against, and a way to build a
// keyframed motion of them for the tests of what runs it.
#pragma once

#include <cmath>
#include <cstddef>
#include <memory>
#include <numbers>
#include <vector>

#include "motion/motion.hpp"

namespace jointd::test {

inline constexpr double kTwoPi = 2 * std::numbers::pi;

// rest + amplitude (1 - cos 2 pi phase) / 2, and its time derivative.
struct ClosedCrouch {
  std::vector<double> rest, amplitude;
  double period = 1;
  double position(std::size_t j, double phase) const {
    return rest[j] + amplitude[j] * 0.5 * (1 - std::cos(kTwoPi * phase));
  }
  double velocity(std::size_t j, double phase) const {
    return amplitude[j] * 0.5 * kTwoPi * std::sin(kTwoPi * phase) / period;
  }
};

// rest + first (sin 2 pi (phase + shift) - sin 2 pi shift) + second (sin 4 pi (...) - ...).
struct ClosedGait {
  struct Wave {
    double first = 0, second = 0, shift = 0;
  };
  std::vector<double> rest;
  std::vector<Wave> waves;
  double period = 1;
  double position(std::size_t j, double phase) const {
    const Wave& w = waves[j];
    const double angle = kTwoPi * (phase + w.shift);
    return rest[j] + w.first * (std::sin(angle) - std::sin(kTwoPi * w.shift)) +
           w.second * (std::sin(2 * angle) - std::sin(2 * kTwoPi * w.shift));
  }
  double velocity(std::size_t j, double phase) const {
    const Wave& w = waves[j];
    const double angle = kTwoPi * (phase + w.shift);
    return kTwoPi / period * (w.first * std::cos(angle) + 2 * w.second * std::cos(2 * angle));
  }
};

// The keyframed motion of `form` at `keyframes` equispaced phases.
template <class ClosedForm>
std::unique_ptr<motion::CyclicMotion> keyframed(const ClosedForm& form, std::size_t joints,
                                                std::size_t keyframes = 16) {
  std::vector<motion::JointPath> paths;
  for (std::size_t j = 0; j < joints; ++j) {
    std::vector<double> track(keyframes);
    for (std::size_t k = 0; k < keyframes; ++k) {
      track[k] = form.position(j, static_cast<double>(k) / static_cast<double>(keyframes));
    }
    paths.emplace_back(track);
  }
  return std::make_unique<motion::CyclicMotion>(std::move(paths), form.period);
}

}  // namespace jointd::test
