#include "params.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <string>

namespace jointd::loader {
namespace {

std::span<const jointd_param_decl> decls(const jointd_controller_descriptor& d) {
  return {d.params, d.param_count};
}

std::string qualified_name(const jointd_controller_descriptor& d, const jointd_param_decl& p) {
  return fmt::format("{}.{}", d.name, p.name);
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

namespace {

// Validated descriptors have min_value 0 and max_value count − 1 for enums.
std::size_t choice_count(const jointd_param_decl& p) {
  return static_cast<std::size_t>(p.max_value) + 1;
}

std::string choice_list(const jointd_param_decl& p, std::string_view quote = "") {
  std::string list;
  for (std::size_t i = 0; i < choice_count(p); ++i) {
    list += fmt::format("{}{}{}{}", i == 0 ? "" : ", ", quote, p.choices[i], quote);
  }
  return list;
}

std::string_view trimmed(std::string_view text) {
  const auto is_space = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  while (!text.empty() && is_space(text.front())) text.remove_prefix(1);
  while (!text.empty() && is_space(text.back())) text.remove_suffix(1);
  return text;
}

bool equals_ignoring_case(std::string_view a, std::string_view b) {
  const auto lower = [](char c) { return c >= 'A' && c <= 'Z' ? static_cast<char>(c + 32) : c; };
  return a.size() == b.size() && std::equal(a.begin(), a.end(), b.begin(),
                                            [&](char x, char y) { return lower(x) == lower(y); });
}

bool is_whole(double value) {
  return value == std::trunc(value);
}

// Why `value` does not fit its declaration, "" when it does. Shared by the text and number paths
// so both refuse the same values with the same words.
std::string value_problem(const jointd_param_decl& p, double value) {
  if (!std::isfinite(value)) return fmt::format("{} is not a finite number", value);
  switch (p.type) {
    case JOINTD_PARAM_BOOL:
      if (value != 0.0 && value != 1.0) return fmt::format("{} is not a bool; use 0 or 1", value);
      return {};
    case JOINTD_PARAM_ENUM:
      if (!is_whole(value) || value < p.min_value || value > p.max_value) {
        return fmt::format("{} is not a choice index in [0, {}] ({})", value, p.max_value,
                           choice_list(p));
      }
      return {};
    case JOINTD_PARAM_INT:
      if (!is_whole(value)) return fmt::format("{} is not a whole number", value);
      break;
    case JOINTD_PARAM_DOUBLE:
      break;
  }
  if (value < p.min_value || value > p.max_value) {
    return fmt::format("{} is outside [{}, {}]{}{}", value, p.min_value, p.max_value,
                       *p.unit == '\0' ? "" : " ", p.unit);
  }
  return {};
}

struct Parsed {
  double value = 0.0;
  std::string error;
};

Parsed parse_value(const jointd_param_decl& p, std::string_view raw) {
  const std::string_view text = trimmed(raw);
  switch (p.type) {
    case JOINTD_PARAM_BOOL:
      if (text == "1" || equals_ignoring_case(text, "true")) return {1.0, {}};
      if (text == "0" || equals_ignoring_case(text, "false")) return {0.0, {}};
      return {0.0, fmt::format("\"{}\" is not a bool; use true, false, 1 or 0", text)};
    case JOINTD_PARAM_ENUM:
      for (std::size_t i = 0; i < choice_count(p); ++i) {
        if (text == p.choices[i]) return {static_cast<double>(i), {}};
      }
      return {0.0, fmt::format("\"{}\" is not one of {}", text, choice_list(p))};
    case JOINTD_PARAM_DOUBLE:
    case JOINTD_PARAM_INT:
      break;
  }
  // from_chars takes no leading '+', which people and YAML do write.
  const std::string_view digits =
      text.size() > 1 && text.front() == '+' && text[1] != '-' ? text.substr(1) : text;
  double value = 0.0;
  const auto [end, error] = std::from_chars(digits.data(), digits.data() + digits.size(), value);
  if (digits.empty() || error != std::errc() || end != digits.data() + digits.size()) {
    return {0.0, fmt::format("\"{}\" is not a number", text)};
  }
  return {value, {}};
}

struct Located {
  std::size_t index = 0;
  std::string error;
};

Located locate(const jointd_controller_descriptor& d, std::span<double> values,
               std::string_view name, ParamChange when) {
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
  const jointd_param_decl& p = d.params[*index];
  if (when == ParamChange::kWhileActive && (p.flags & JOINTD_PARAM_RUNTIME) == 0u) {
    return {*index, fmt::format("{} cannot change while the controller runs; it takes effect at "
                                "configure",
                                qualified_name(d, p))};
  }
  return {*index, {}};
}

std::string store(const jointd_controller_descriptor& d, std::span<double> values,
                  std::size_t index, double value) {
  const jointd_param_decl& p = d.params[index];
  if (std::string problem = value_problem(p, value); !problem.empty()) {
    return fmt::format("{}: {}", qualified_name(d, p), problem);
  }
  values[index] = value;
  return {};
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
  switch (p.type) {
    case JOINTD_PARAM_BOOL:
      return "false, true";
    case JOINTD_PARAM_ENUM:
      return choice_list(p, "`");
    case JOINTD_PARAM_DOUBLE:
    case JOINTD_PARAM_INT:
      break;
  }
  return fmt::format("[{}, {}]", p.min_value, p.max_value);
}

}  // namespace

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
  const Located located = locate(descriptor, values, name, when);
  if (!located.error.empty()) return located.error;
  const jointd_param_decl& p = descriptor.params[located.index];
  const Parsed parsed = parse_value(p, text);
  if (!parsed.error.empty())
    return fmt::format("{}: {}", qualified_name(descriptor, p), parsed.error);
  return store(descriptor, values, located.index, parsed.value);
}

std::string set_param(const jointd_controller_descriptor& descriptor, std::span<double> values,
                      std::string_view name, double value, ParamChange when) {
  const Located located = locate(descriptor, values, name, when);
  if (!located.error.empty()) return located.error;
  return store(descriptor, values, located.index, value);
}

std::string format_param_value(const jointd_param_decl& decl, double value) {
  switch (decl.type) {
    case JOINTD_PARAM_BOOL:
      return value != 0.0 ? "true" : "false";
    case JOINTD_PARAM_ENUM:
      if (is_whole(value) && value >= 0.0 && value < static_cast<double>(choice_count(decl))) {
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
      "| Parameter | Type | Unit | Range | Default | Runtime | Description |\n"
      "|---|---|---|---|---|---|---|\n";
  for (const jointd_param_decl& p : decls(descriptor)) {
    table +=
        fmt::format("| `{}` | {} | {} | {} | {} | {} | {} |\n", p.name, param_type_name(p.type),
                    cell(p.unit), range_cell(p), cell(format_param_value(p, p.default_value)),
                    (p.flags & JOINTD_PARAM_RUNTIME) != 0u ? "yes" : "no", cell(p.doc));
  }
  return table;
}

}  // namespace jointd::loader
