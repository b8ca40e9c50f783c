// The simulated GuRoo behind the HAL, whichever engine moves it: the boards' firmware and bus
// (board_firmware.hpp), the feet's load cells (load_cells.hpp) and the scenario's events around a
// Plant (plant.hpp) that `make_plant` builds from `hal.sim`. Lockstep clock: advance() simulates
// exactly one period. Same config and seed, same run, bit for bit. `name` is the backend's, for
// its messages.
#pragma once

#include <jointd/sim/sim_backend.hpp>

#include "plant.hpp"

#include <functional>
#include <memory>
#include <string>

namespace jointd::sim {

using PlantFactory = std::function<std::unique_ptr<Plant>(const SimConfig&)>;

std::unique_ptr<SimBackend> make_simulator(std::string name, PlantFactory make_plant);

}  // namespace jointd::sim
