#include <jointd/sim/mujoco_backend.hpp>

#include "../src/simulator.hpp"
#include "mujoco_plant.hpp"

namespace jointd::sim {

std::unique_ptr<SimBackend> make_mujoco_backend() {
  return make_simulator("mujoco", mujoco::make_mujoco_plant);
}

}  // namespace jointd::sim
