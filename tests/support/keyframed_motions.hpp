// Keyframed motions sampled from the shapes (motion/motion.hpp) they are measured against: the
// interpolant of a motion of one or two harmonics reproduces it within rounding.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <memory>
#include <utility>
#include <vector>

#include "motion/motion.hpp"

namespace jointd::test {

// The keyframed motion through `shape` at `keyframes` equispaced phases.
inline std::unique_ptr<motion::CyclicMotion> keyframed(const motion::CyclicMotion& shape,
                                                       std::size_t keyframes = 16) {
  const std::size_t n = shape.joints();
  std::vector<std::vector<double>> tracks(n, std::vector<double>(keyframes));
  std::vector<double> q(n), v(n);
  for (std::size_t k = 0; k < keyframes; ++k) {
    shape.sample(static_cast<double>(k) / static_cast<double>(keyframes), q, v);
    for (std::size_t j = 0; j < n; ++j) tracks[j][k] = q[j];
  }
  std::vector<motion::JointPath> paths;
  for (const std::vector<double>& track : tracks) paths.emplace_back(track);
  return std::make_unique<motion::KeyframedMotion>(std::move(paths), shape.period());
}

// The largest difference of position (rad) and velocity (rad/s) between `a` and `b` at the
// phases (i + offset) / phases.
inline std::pair<double, double> largest_difference(const motion::CyclicMotion& a,
                                                    const motion::CyclicMotion& b, int phases,
                                                    double offset = 0) {
  const std::size_t n = a.joints();
  std::vector<double> qa(n), va(n), qb(n), vb(n);
  double position = 0, velocity = 0;
  for (int i = 0; i < phases; ++i) {
    const double phase = (i + offset) / phases;
    a.sample(phase, qa, va);
    b.sample(phase, qb, vb);
    for (std::size_t j = 0; j < n; ++j) {
      position = std::max(position, std::abs(qa[j] - qb[j]));
      velocity = std::max(velocity, std::abs(va[j] - vb[j]));
    }
  }
  return {position, velocity};
}

}  // namespace jointd::test
