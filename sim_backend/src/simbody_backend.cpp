#include <jointd/sim/sim_backend.hpp>

#include "simulator.hpp"

namespace jointd::sim {

std::unique_ptr<SimBackend> make_sim_backend() {
  return make_simulator("sim", make_simbody_plant);
}

}  // namespace jointd::sim
