// The phase axis the phase-indexed learners (FAM, ILC) share, so they read a motion's phase the
// same way: evenly spaced triangular sets whose width equals their spacing, so adjacent sets
// overlap and the memberships always sum to 1 (the GuRoo paper's eq. 1). Header-only, [RT].
#pragma once

#include <array>
#include <cmath>
#include <cstdint>

namespace jointd::plugin {

// The two sets an input activates on an axis.
struct Activation {
  std::array<std::uint32_t, 2> index{};
  std::array<double, 2> membership{};
};

// `sets` centres at k / sets on [0, 1), wrapping (phase 1 is phase 0).
inline Activation activate_phase(double phase, std::uint32_t sets) noexcept {
  double position = (phase - std::floor(phase)) * sets;
  if (position >= sets) position = 0;  // phase a hair below an integer rounds up to 1.0
  const auto lower = static_cast<std::uint32_t>(position);
  const double upper_share = position - lower;
  const std::uint32_t upper = lower + 1 == sets ? 0 : lower + 1;  // no division on the RT path
  return Activation{{lower, upper}, {1.0 - upper_share, upper_share}};
}

}  // namespace jointd::plugin
