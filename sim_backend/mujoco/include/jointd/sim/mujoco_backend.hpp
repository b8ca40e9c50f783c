// The `mujoco` HAL backend: the GuRoo of `hal.sim` — the same URDF, motor and servo laws, boards,
// bus delays, sensor noise and load cells as the `sim` backend — with MuJoCo 2.2 moving it in
// place of Simbody: MuJoCo's own mass matrix, soft contact and friction cone, and its Euler step
// (implicit in the joints' damping). Lockstep and deterministic like `sim`. How the two models
// correspond and where they cannot: docs/guroo-model.md.
#pragma once

#include <jointd/sim/sim_backend.hpp>

#include <memory>

namespace jointd::sim {

std::unique_ptr<SimBackend> make_mujoco_backend();

}  // namespace jointd::sim
