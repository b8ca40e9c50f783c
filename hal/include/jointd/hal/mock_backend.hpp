// The `mock` backend: the GuRoo joint map without physics, for daemon tests. Each DC-motor joint's
// velocity follows its voltage through a first-order lag (speed_per_volt, time_constant_s) and its
// current is the share of the voltage not balanced by back-EMF; each servo follows its target
// through the same lag. Joints stop at their range. Lockstep clock: advance() is one period.
// Feet, where named, stand: the robot's weight shared evenly by every cell of every foot, always
// (no geometry, no contact; the cells' positions are all 0 in the foot's link, named as the foot).
//
//   hal:
//     backend: mock
//     mock: {speed_per_volt: 0.1, time_constant_s: 0.02, amps_per_volt: 0.5,   # all optional
//            feet: [l_foot, r_foot], foot_cells: 4, weight_n: 340}           # default: no feet
#pragma once

#include <jointd/hal/backend.hpp>
#include <jointd/settings/fields.hpp>

#include <array>
#include <cstddef>
#include <memory>
#include <tuple>

namespace jointd::hal {

// `hal.mock`, declared once; `feet` (a list of names) is read by hand.
struct MockSettings {
  double speed_per_volt = 0.1;
  double time_constant_s = 0.02;
  double amps_per_volt = 0.5;
  std::size_t foot_cells = 4;
  double weight_n = 340.0;

  static constexpr auto fields() {
    using S = MockSettings;
    using settings::number;
    return std::tuple{
        number("speed_per_volt", &S::speed_per_volt, 1e-6, 1e3, "rad/s/V",
               "a DC-motor joint's steady speed per volt"),
        number("time_constant_s", &S::time_constant_s, 1e-6, 1e3, "s",
               "of the first-order lag every joint follows its command through"),
        number("amps_per_volt", &S::amps_per_volt, 0, 1e3, "A/V",
               "the current of the voltage not balanced by back-EMF"),
        number("foot_cells", &S::foot_cells, 1, kMaxFootCells, "", "load cells on each foot"),
        number("weight_n", &S::weight_n, 0.0, 1e5, "N",
               "the robot's weight, shared evenly by every cell of every foot"),
    };
  }
};

inline constexpr std::array kMockExtraKeys{
    settings::ExtraKey{"feet", "list of names", "[] (no feet)",
                       "the feet, each standing on its cells; named as their links"},
};

std::unique_ptr<Backend> make_mock_backend();

}  // namespace jointd::hal
