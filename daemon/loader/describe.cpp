#include "describe.hpp"

#include <fmt/format.h>
#include <fmt/ranges.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <string_view>
#include <system_error>
#include <vector>

#include "params.hpp"
#include "plugin_loader.hpp"

namespace jointd::loader {
namespace {

constexpr std::string_view kPrefix = "jointd_";
constexpr std::string_view kSuffix = ".so";

std::string json_string(std::string_view text) {
  std::string out = "\"";
  for (const char c : text) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          out += fmt::format("\\u{:04x}", static_cast<unsigned>(c));
        } else {
          out += c;
        }
    }
  }
  return out + "\"";
}

// Shortest text that reads back as the same double (fmt's default); JSON has no infinity.
std::string json_number(double value) {
  return std::isfinite(value) ? fmt::format("{}", value) : std::string("null");
}

std::string param_json(const jointd_param_decl& decl) {
  std::string out = fmt::format(
      R"({{"name": {}, "type": "{}", "unit": {}, "min": {}, "max": {}, "default": {}, "doc": {}, )"
      R"("runtime": {}, "limit": {}, "auto": {})",
      json_string(decl.name), param_type_name(decl.type), json_string(decl.unit),
      json_number(decl.min_value), json_number(decl.max_value), json_number(decl.default_value),
      json_string(decl.doc), (decl.flags & JOINTD_PARAM_RUNTIME) != 0 ? "true" : "false",
      (decl.flags & JOINTD_PARAM_LIMIT) != 0 ? "true" : "false",
      (decl.flags & JOINTD_PARAM_AUTO) != 0 ? "true" : "false");
  if (decl.type == JOINTD_PARAM_ENUM && decl.choices != nullptr) {
    std::vector<std::string> choices;
    for (const char* const* c = decl.choices; *c != nullptr; ++c)
      choices.push_back(json_string(*c));
    out += fmt::format(R"(, "choices": [{}])", fmt::join(choices, ", "));
  }
  return out + "}";
}

std::string plugin_json(const ControllerPlugin& plugin) {
  const auto& d = plugin.descriptor();
  std::vector<std::string> params;
  for (std::size_t i = 0; i < d.param_count; ++i) params.push_back(param_json(d.params[i]));
  return fmt::format(R"({{"name": {}, "summary": {}, "rate": "{}", "path": {}, "params": [{}]}})",
                     json_string(d.name), json_string(d.summary),
                     d.rate == JOINTD_RATE_JOINT ? "joint" : "trajectory",
                     json_string(plugin.path().string()), fmt::join(params, ",\n    "));
}

// Name -> path of the plugin the daemon would load for that name.
std::map<std::string, std::filesystem::path> plugin_files(
    std::span<const std::filesystem::path> search_dirs) {
  std::map<std::string, std::filesystem::path> files;
  for (const auto& dir : search_dirs) {
    std::error_code ec;
    std::vector<std::filesystem::path> found;
    for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
      const std::string file = entry.path().filename().string();
      if (file.size() > kPrefix.size() + kSuffix.size() && file.starts_with(kPrefix) &&
          file.ends_with(kSuffix)) {
        found.push_back(entry.path());
      }
    }
    std::sort(found.begin(), found.end());
    for (const auto& path : found) {
      const std::string file = path.filename().string();
      const std::string name =
          file.substr(kPrefix.size(), file.size() - kPrefix.size() - kSuffix.size());
      files.emplace(name, path);  // an earlier folder's plugin of that name stays
    }
  }
  return files;
}

}  // namespace

std::string describe_plugins_json(std::span<const std::filesystem::path> search_dirs) {
  std::vector<std::string> plugins;
  std::vector<std::string> refused;
  for (const auto& [name, path] : plugin_files(search_dirs)) {
    try {
      plugins.push_back(plugin_json(load_controller_plugin(path)));
    } catch (const PluginLoadError& e) {
      refused.push_back(fmt::format(R"({{"path": {}, "reason": {}}})", json_string(path.string()),
                                    json_string(e.what())));
    }
  }
  return fmt::format("{{\"plugins\": [\n  {}\n],\n\"refused\": [{}]}}\n",
                     fmt::join(plugins, ",\n  "), fmt::join(refused, ",\n  "));
}

std::string describe_plugins_markdown(std::span<const std::filesystem::path> search_dirs) {
  std::vector<std::string> sections;
  for (const auto& [name, path] : plugin_files(search_dirs)) {
    try {
      const ControllerPlugin plugin = load_controller_plugin(path);
      const auto& d = plugin.descriptor();
      sections.push_back(fmt::format(
          "### `{}`\n\n{} (runs at {}).\n\n{}", d.name, d.summary,
          d.rate == JOINTD_RATE_JOINT ? "the joint loop's rate" : "the trajectory task's rate",
          param_table_markdown(d)));
    } catch (const PluginLoadError& e) {
      sections.push_back(fmt::format("### `{}`\n\nNot loadable: {}\n", name, e.what()));
    }
  }
  return fmt::format("{}", fmt::join(sections, "\n"));
}

}  // namespace jointd::loader
