// The reference of the declared config sections (`daemon`, `daemon.control`, `supervisor`, the
// backends') and of the counters `stats` and the run report publish, as Markdown, from their one
// declaration (settings/fields.hpp). `jointd --describe-config` prints it; docs/configuration.md
// holds it between markers, and the test config_reference_docs keeps the two equal.
#pragma once

#include <string>
#include <string_view>

namespace jointd::app {

// `backend_sections`: the HAL backends' declared sections, placed before the counters;
// `backend_counters`: table rows of the backends' own counters (`stats` and the report's
// "backend"), after the daemon's.
std::string config_reference(std::string_view backend_sections,
                             std::string_view backend_counters = {});

}  // namespace jointd::app
