// The Markdown reference of structs with declared fields (fields.hpp): a table per config
// section (key, default, range, unit, meaning) and rows per counters struct. What
// `jointd --describe-config` prints and docs/configuration.md holds comes from here.
#pragma once

#include <fmt/format.h>
#include <jointd/settings/fields.hpp>

#include <cmath>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <type_traits>

namespace jointd::settings {

namespace table {

inline constexpr std::string_view kNone = "—";

inline std::string code(std::string_view text) {
  return text.empty() ? std::string(kNone) : fmt::format("`{}`", text);
}

// Text in a table cell: a '|' of its own would end the cell.
inline std::string cell(std::string_view text) {
  std::string escaped;
  for (const char c : text) {
    if (c == '|') escaped += '\\';
    escaped += c;
  }
  return escaped;
}

// Five significant digits: a default kept in radians shows as the degrees it was set in.
inline std::string number_text(double value) {
  return fmt::format("{:.5g}", value);
}

// A settings field's default as shown (degrees for angles).
inline constexpr std::string_view kRequired = "required";

template <class F>
std::string default_text(const F& field) {
  using T = typename F::value_type;
  const typename F::owner_type defaults{};
  if (field.required) return std::string(kRequired);
  if constexpr (std::is_same_v<T, bool>) {
    return field.of(defaults) ? "true" : "false";
  } else if constexpr (std::is_integral_v<T>) {
    return fmt::format("{}", field.of(defaults));
  } else if constexpr (std::is_floating_point_v<T>) {
    return number_text(settings::shown(field, defaults));
  } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
    return code(field.of(defaults).string());
  } else {
    return code(field.of(defaults));
  }
}

template <class Owner, class E, std::size_t N>
std::string default_text(const Choice<Owner, E, N>& field) {
  if (field.required) return std::string(kRequired);
  return code(field.names[static_cast<std::size_t>(field.of(Owner{}))]);
}

template <class Owner, class E, std::size_t N>
std::string range_text(const Choice<Owner, E, N>& field) {
  std::string names;
  for (const std::string_view name : field.names) {
    names += (names.empty() ? "" : ", ") + code(name);
  }
  return names;
}

template <class F>
std::string range_text(const F& field) {
  using T = typename F::value_type;
  const std::string_view from = field.above_min ? "> " : "";
  if constexpr (std::is_same_v<T, bool>) {
    return "true, false";
  } else if constexpr (std::is_integral_v<T>) {
    return fmt::format("{}{} .. {}", from, static_cast<long long>(field.min),
                       static_cast<long long>(field.max));
  } else if constexpr (std::is_floating_point_v<T>) {
    if (std::isinf(field.max)) return (field.above_min ? "> " : "≥ ") + number_text(field.min);
    return std::string(from) + number_text(field.min) + " .. " + number_text(field.max);
  } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
    return "path";
  } else {
    return "text";
  }
}

// One section: its declared fields, then the keys read by hand.
template <class Settings>
std::string section_table(std::string_view path, std::string_view about,
                          std::span<const ExtraKey> hand_read = {}) {
  std::string table = fmt::format("### `{}`\n\n{}\n\n", path, about);
  table += "| key | default | range | unit | meaning |\n|---|---|---|---|---|\n";
  settings::for_each_field<Settings>([&](const auto& field) {
    table += fmt::format("| `{}` | {} | {} | {} | {} |\n", field.key, default_text(field),
                         range_text(field), field.unit, cell(field.doc));
  });
  for (const ExtraKey& key : hand_read) {
    table += fmt::format("| `{}` | {} | {} |  | {} |\n", key.key,
                         key.fallback.empty() ? kNone : key.fallback, key.value, cell(key.doc));
  }
  return table + "\n";
}

// The rows of one counters struct, its keys under `prefix` in the JSON.
template <class Counters>
std::string counter_rows(std::string_view prefix, std::string_view counted_by) {
  std::string rows;
  settings::for_each_field<Counters>([&](const auto& field) {
    rows += fmt::format("| `{}{}` | {} | {} |\n", prefix, field.key, counted_by, cell(field.doc));
  });
  return rows;
}

}  // namespace table

using table::counter_rows;
using table::section_table;

}  // namespace jointd::settings
