// The parameter declarations of every loadable controller plugin as JSON (`jointd --describe`):
// what tools such as jointd-tune (tools/tune/) build their search spaces from, so that no tool
// repeats a plugin's names, types, ranges or choices; and the same as the docs' Markdown.
#pragma once

#include <filesystem>
#include <span>
#include <string>

namespace jointd::loader {

// Every `jointd_<name>.so` in `search_dirs`, the first folder holding a name winning as when the
// daemon loads it by name. {"plugins": [{name, summary, rate, path, params: [{name, type, unit,
// min, max, default, doc, runtime, limit, choices?}]}], "refused": [{path, reason}]}: a plugin
// that does not load is listed with why, never skipped silently.
std::string describe_plugins_json(std::span<const std::filesystem::path> search_dirs);

// The same plugins' parameters as Markdown (`jointd --plugin-reference DIR`, the block of
// docs/configuration.md): a section and a table (param_table_markdown) per plugin, by name; a
// plugin that does not load is a line saying why.
std::string describe_plugins_markdown(std::span<const std::filesystem::path> search_dirs);

}  // namespace jointd::loader
