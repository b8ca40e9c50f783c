// The reference of the declared config sections (`daemon`, `daemon.control`, `supervisor`) and of
// the counters `stats` and the run report publish, as Markdown, from their one declaration
// (settings/fields.hpp). `jointd --describe-config` prints it; docs/configuration.md holds it
// between markers, and the test config_reference_docs keeps the two equal.
#pragma once

#include <string>

namespace jointd::app {

std::string config_reference();

}  // namespace jointd::app
