#include "backends.hpp"

#include <jointd/hal/mock_backend.hpp>
#include <jointd/sim/sim_backend.hpp>

namespace jointd::app {

const hal::Registry& backend_registry() {
  static const hal::Registry registry = [] {
    hal::Registry r;
    r.add("mock", [] { return hal::make_mock_backend(); });
    r.add("sim", [] { return sim::make_sim_backend(); });
    return r;
  }();
  return registry;
}

}  // namespace jointd::app
