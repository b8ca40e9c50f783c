#include "backends.hpp"

#include <jointd/hal/mock_backend.hpp>

namespace jointd::app {

const hal::Registry& backend_registry() {
  static const hal::Registry registry = [] {
    hal::Registry r;
    r.add("mock", [] { return hal::make_mock_backend(); });
    return r;
  }();
  return registry;
}

}  // namespace jointd::app
