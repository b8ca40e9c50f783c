// The HAL backends this daemon knows by name: the daemon is where rooms are wired together.
#pragma once

#include <jointd/hal/backend.hpp>

namespace jointd::app {

const hal::Registry& backend_registry();

}  // namespace jointd::app
