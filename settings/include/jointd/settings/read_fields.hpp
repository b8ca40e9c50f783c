// Reads a YAML section into a struct with declared fields (fields.hpp): every key of the section
// must be a declared field or one of `other_keys` (which the caller reads itself); an absent key
// keeps the member's default; a value outside the declared range is refused with file:line.
#pragma once

#include <jointd/settings/config_reader.hpp>
#include <jointd/settings/fields.hpp>

#include <filesystem>
#include <initializer_list>
#include <string>
#include <string_view>
#include <type_traits>
#include <vector>

namespace jointd::settings {

template <class F>
void read_field(const ConfigReader& value, const F& field, typename F::owner_type& into) {
  using T = typename F::value_type;
  T& member = field.of(into);
  if constexpr (std::is_same_v<T, bool>) {
    member = value.boolean_or(member);
  } else if constexpr (std::is_integral_v<T>) {
    member = static_cast<T>(value.integer_or(
        static_cast<long>(member), static_cast<long>(field.min), static_cast<long>(field.max)));
  } else if constexpr (std::is_floating_point_v<T>) {
    member = value.number_or(member / field.scale, field.min, field.max) * field.scale;
  } else if constexpr (std::is_same_v<T, std::filesystem::path>) {
    if (value.defined()) member = value.path_value();
  } else {
    static_assert(std::is_same_v<T, std::string>, "no YAML reading for this field type");
    if (value.defined()) member = value.text();
  }
}

// The declared keys of `Struct` followed by `other_keys`.
template <class Struct>
std::vector<std::string_view> declared_keys(std::initializer_list<std::string_view> other_keys) {
  std::vector<std::string_view> keys;
  for_each_field<Struct>([&](const auto& field) { keys.push_back(field.key); });
  keys.insert(keys.end(), other_keys.begin(), other_keys.end());
  return keys;
}

template <class Struct>
void read_fields(const ConfigReader& section, Struct& into,
                 std::initializer_list<std::string_view> other_keys = {}) {
  if (!section.defined()) return;
  section.allow_only(declared_keys<Struct>(other_keys));
  for_each_field<Struct>([&](const auto& field) { read_field(section[field.key], field, into); });
}

}  // namespace jointd::settings
