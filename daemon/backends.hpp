// The HAL backends this daemon knows by name: the daemon is where rooms are wired together.
#pragma once

#include <jointd/hal/backend.hpp>

#include <string>

namespace jointd::app {

const hal::Registry& backend_registry();

// The reference of the backends' declared config sections (Markdown, settings/field_table.hpp),
// printed after the daemon's by `jointd --describe-config`.
std::string backend_config_reference();
// The rows of the backends' own counters (hal::Backend::read_counters), keyed as `stats` and the
// run report show them: `backend.<key>`.
std::string backend_counter_reference();

}  // namespace jointd::app
