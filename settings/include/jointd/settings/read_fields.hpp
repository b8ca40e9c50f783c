// Reads a YAML section into a struct with declared fields (fields.hpp): every key of the section
// must be a declared field or one of `other_keys` (which the caller reads itself); an absent key
// keeps the member's default; a value outside the declared range is refused with file:line.
#pragma once

#include <jointd/settings/config_reader.hpp>
#include <jointd/settings/fields.hpp>

#include <array>
#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <tuple>
#include <type_traits>
#include <vector>

namespace jointd::settings {

// What a value at or below a field's exclusive minimum is told.
inline std::string above(double min) {
  std::string text = std::to_string(min);
  text.erase(text.find_last_not_of('0') + 1);
  if (text.back() == '.') text.pop_back();
  return "expected a value above " + text;
}

template <class Owner, class T>
void read_field(const ConfigReader& value, const Field<Owner, T>& field, Owner& into) {
  T& member = field.of(into);
  if constexpr (std::is_same_v<T, bool>) {
    member = value.boolean_or(member);
  } else if constexpr (std::is_integral_v<T>) {
    const auto min = static_cast<long>(field.min);
    const auto max = static_cast<long>(field.max);
    member = static_cast<T>(field.required ? value.integer(min, max)
                                           : value.integer_or(static_cast<long>(member), min, max));
    if (field.above_min && value.defined() && static_cast<long>(member) <= min) {
      value.fail(above(field.min));
    }
  } else if constexpr (std::is_floating_point_v<T>) {
    const double shown = field.required
                             ? value.number(field.min, field.max)
                             : value.number_or(member / field.scale, field.min, field.max);
    if (field.above_min && value.defined() && shown <= field.min) value.fail(above(field.min));
    member = static_cast<T>(shown * field.scale);
  } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
    if (value.defined() || field.required) member = value.path_value();
  } else {
    static_assert(std::is_same_v<T, std::string>, "no YAML reading for this field type");
    if (value.defined() || field.required) member = value.text();
  }
}

template <class Owner, class E, std::size_t N>
void read_field(const ConfigReader& value, const Choice<Owner, E, N>& field, Owner& into) {
  if (value.defined() || field.required) field.of(into) = static_cast<E>(value.choice(field.names));
}

// The declared keys of `Struct` followed by `other_keys`.
template <class Struct>
std::vector<std::string_view> declared_keys(std::initializer_list<std::string_view> other_keys) {
  std::vector<std::string_view> keys;
  keys.reserve(field_count<Struct>() + other_keys.size());
  for_each_field<Struct>([&](const auto& field) { keys.push_back(field.key); });
  for (const std::string_view key : other_keys) keys.push_back(key);
  return keys;
}

template <class Struct>
constexpr bool has_required_field() noexcept {
  bool any = false;
  for_each_field<Struct>([&](const auto& field) { any = any || field.required; });
  return any;
}

// A missing section is all defaults, or refused where a field has none.
template <class Struct>
void read_fields(const ConfigReader& section, Struct& into,
                 std::initializer_list<std::string_view> other_keys = {}) {
  if (!section.defined()) {
    if (has_required_field<Struct>()) section.require_map();
    return;
  }
  section.allow_only(declared_keys<Struct>(other_keys));
  for_each_field<Struct>([&](const auto& field) { read_field(section[field.key], field, into); });
}

// The one declared field of `Struct` named `key`, from its section, for a reader of a key another
// section owns (hal.urdf, which the daemon's balance estimate and live view read too).
template <class Struct>
void read_declared(const ConfigReader& section, std::string_view key, Struct& into) {
  for_each_field<Struct>([&](const auto& field) {
    if (field.key == key) read_field(section[field.key], field, into);
  });
}

// The same, the keys read by hand declared beside the fields (for the reference) as `hand_read`.
template <class Struct, std::size_t N>
void read_fields(const ConfigReader& section, Struct& into,
                 const std::array<ExtraKey, N>& hand_read) {
  std::apply([&](const auto&... other) { read_fields(section, into, {other.key...}); }, hand_read);
}

// A section read wholly by hand: every key must be one of `hand_read`.
template <std::size_t N>
void allow_only(const ConfigReader& section, const std::array<ExtraKey, N>& hand_read) {
  std::array<std::string_view, N> keys;
  for (std::size_t i = 0; i < N; ++i) keys[i] = hand_read[i].key;
  section.allow_only(std::span<const std::string_view>(keys));
}

}  // namespace jointd::settings
