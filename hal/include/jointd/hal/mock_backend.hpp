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

#include <memory>

namespace jointd::hal {

std::unique_ptr<Backend> make_mock_backend();

}  // namespace jointd::hal
