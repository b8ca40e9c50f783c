// The simulated feet's load cells, `hal.sim.foot_sensors`, declared once (settings/fields.hpp):
// every contact sphere of a foot link is a cell reading that sphere's normal force against the
// floor, with the sensor's offset, seeded Gaussian noise, saturation and delay. The defaults are
// an ideal sensor: exact, undelayed, and never clipping GuRoo's weight.
#pragma once

#include <jointd/settings/fields.hpp>

#include <cstdint>
#include <tuple>

namespace jointd::sim {

struct FootSensorSettings {
  double noise_n = 0;
  double offset_n = 0;
  double saturation_n = 5000;
  std::uint32_t delay_ticks = 0;

  static constexpr auto fields() {
    using S = FootSensorSettings;
    return std::tuple{
        settings::number("noise_n", &S::noise_n, 0.0, 1000.0, "N",
                         "σ of Gaussian noise on each cell's reading (seeded from hal.sim.seed, a "
                         "stream of its own: the joints' readings do not change with it)"),
        settings::number("offset_n", &S::offset_n, -1000.0, 1000.0, "N",
                         "added to every cell's reading (a zero drift)"),
        settings::number("saturation_n", &S::saturation_n, 1.0, 1e5, "N",
                         "a cell reads at most this (FootInfo::cell_limit); readings are clamped "
                         "to [0, saturation_n]"),
        settings::number("delay_ticks", &S::delay_ticks, 0, 1000, "ticks",
                         "the readings reach the daemon this many periods late"),
    };
  }
};

}  // namespace jointd::sim
