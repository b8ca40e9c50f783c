#include "params.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

namespace jointd::loader {
namespace {

std::span<const jointd_param_decl> decls(const jointd_controller_descriptor& d) {
  return {d.params, d.param_count};
}

bool is_whole(double value) {
  return value == std::trunc(value);
}

struct Located {
  std::size_t index = 0;
  std::string error;
};

Located locate(const jointd_controller_descriptor& d, std::span<double> values,
               std::string_view name) {
  if (values.size() != d.param_count) {
    return {0, fmt::format("{}: {} parameter values given, the controller declares {}", d.name,
                           values.size(), d.param_count)};
  }
  const std::optional<std::size_t> index = find_param(d, name);
  if (!index) {
    std::string known;
    for (const jointd_param_decl& p : decls(d))
      known += fmt::format("{}{}", known.empty() ? "" : ", ", p.name);
    return {0, fmt::format("{}: no parameter \"{}\"; it has {}", d.name, name,
                           known.empty() ? std::string("none") : known)};
  }
  return {*index, {}};
}

std::string store(std::span<double> values, std::size_t index, ParamVerdict verdict) {
  if (verdict.admitted()) values[index] = verdict.value;
  return std::move(verdict.problem);
}

// Markdown table cells must not contain a bare '|'.
std::string cell(std::string_view text) {
  std::string escaped;
  for (char c : text) {
    if (c == '|') escaped += '\\';
    escaped += c;
  }
  return escaped;
}

std::string range_cell(const jointd_param_decl& p) {
  const std::string or_auto = (p.flags & JOINTD_PARAM_AUTO) != 0u ? ", `auto`" : "";
  switch (p.type) {
    case JOINTD_PARAM_BOOL:
      return "false, true";
    case JOINTD_PARAM_ENUM:
      return param_choice_list(p, "`");
    case JOINTD_PARAM_DOUBLE:
    case JOINTD_PARAM_INT:
      break;
  }
  return fmt::format("{} .. {}{}", p.min_value, p.max_value, or_auto);  // as the config reference
}

// A limit may change at runtime only downwards (JOINTD_PARAM_LIMIT).
const char* runtime_cell(const jointd_param_decl& p) {
  if ((p.flags & JOINTD_PARAM_RUNTIME) == 0u) return "no";
  return (p.flags & JOINTD_PARAM_LIMIT) != 0u ? "yes, lowered only" : "yes";
}

}  // namespace

const char* param_type_name(jointd_param_type type) {
  switch (type) {
    case JOINTD_PARAM_DOUBLE:
      return "double";
    case JOINTD_PARAM_INT:
      return "int";
    case JOINTD_PARAM_BOOL:
      return "bool";
    case JOINTD_PARAM_ENUM:
      return "enum";
  }
  return "unknown";
}

std::vector<double> default_param_values(const jointd_controller_descriptor& descriptor) {
  std::vector<double> values;
  values.reserve(descriptor.param_count);
  for (const jointd_param_decl& p : decls(descriptor)) values.push_back(p.default_value);
  return values;
}

std::optional<std::size_t> find_param(const jointd_controller_descriptor& descriptor,
                                      std::string_view name) {
  const auto all = decls(descriptor);
  const auto it = std::find_if(all.begin(), all.end(),
                               [&](const jointd_param_decl& p) { return p.name == name; });
  if (it == all.end()) return std::nullopt;
  return static_cast<std::size_t>(it - all.begin());
}

std::string set_param(const jointd_controller_descriptor& descriptor, std::span<double> values,
                      std::string_view name, std::string_view text, ParamChange when) {
  const Located located = locate(descriptor, values, name);
  if (!located.error.empty()) return located.error;
  return store(values, located.index, ParamPolicy(descriptor, located.index).admit(text, when));
}

std::string set_param(const jointd_controller_descriptor& descriptor, std::span<double> values,
                      std::string_view name, double value, ParamChange when) {
  const Located located = locate(descriptor, values, name);
  if (!located.error.empty()) return located.error;
  return store(values, located.index, ParamPolicy(descriptor, located.index).admit(value, when));
}

std::string format_param_value(const jointd_param_decl& decl, double value) {
  if (param_is_auto(decl, value)) return "auto";
  switch (decl.type) {
    case JOINTD_PARAM_BOOL:
      return value != 0.0 ? "true" : "false";
    case JOINTD_PARAM_ENUM:
      if (is_whole(value) && value >= 0.0 &&
          value < static_cast<double>(param_choice_count(decl))) {
        return decl.choices[static_cast<std::size_t>(value)];
      }
      break;
    case JOINTD_PARAM_INT:
      if (is_whole(value) && std::abs(value) < 1e18) {
        return fmt::format("{}", static_cast<std::int64_t>(value));
      }
      break;
    case JOINTD_PARAM_DOUBLE:
      break;
  }
  return fmt::format("{}", value);
}

std::string param_table_markdown(const jointd_controller_descriptor& descriptor) {
  std::string table =
      "| key | type | default | range | unit | at runtime | meaning |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const jointd_param_decl& p : decls(descriptor)) {
    table += fmt::format("| `{}` | {} | {} | {} | {} | {} | {} |\n", p.name,
                         param_type_name(p.type), cell(format_param_value(p, p.default_value)),
                         range_cell(p), cell(p.unit), runtime_cell(p), cell(p.doc));
  }
  return table;
}

}  // namespace jointd::loader
