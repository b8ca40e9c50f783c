// One declaration per settings or counters struct (the moteus pattern): the struct's member
// initialisers are the defaults, and its static `fields()` lists each member once with its key,
// range, unit and one-line doc. The YAML reader (read_fields.hpp: the allowed keys too), the JSON
// of `stats` and the run report, and the docs tables all walk that one list, so a key, a range or
// a counter's name is written in one place.
//
//   struct Settings {
//     double rise_fraction = 0.05;
//     static constexpr auto fields() {
//       return std::tuple{settings::number("rise_fraction", &Settings::rise_fraction, 0, 10, "",
//                                          "a cycle this much above the best is a rise")};
//     }
//   };
//
// Header-only and free of I/O and allocation, so the real-time rooms declare their structs here.
#pragma once

#include <cstdint>
#include <numbers>
#include <string_view>
#include <tuple>
#include <type_traits>

namespace jointd::settings {

// Angles are kept in radians and shown in degrees: the scale of such a field, and the one
// conversion every output uses.
inline constexpr double kRadiansPerDegree = std::numbers::pi / 180.0;
constexpr double degrees(double radians) noexcept {
  return radians * (180.0 / std::numbers::pi);
}

// How a member is shown in YAML, JSON and the docs: `shown = stored / scale` (a member kept in
// radians and shown in degrees has scale pi/180), within [min, max] as shown.
template <class Owner, class T>
struct Field {
  using owner_type = Owner;
  using value_type = T;
  std::string_view key;
  T Owner::*member;
  double min;
  double max;
  std::string_view unit;
  std::string_view doc;
  double scale;

  constexpr const T& of(const Owner& owner) const noexcept { return owner.*member; }
  constexpr T& of(Owner& owner) const noexcept { return owner.*member; }
};

// A number (floating point or integer) within [min, max], shown in `unit`.
template <class Owner, class T>
constexpr Field<Owner, T> number(std::string_view key, T Owner::*member, double min, double max,
                                 std::string_view unit, std::string_view doc,
                                 double scale = 1.0) noexcept {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  return {key, member, min, max, unit, doc, scale};
}

// A yes/no switch.
template <class Owner>
constexpr Field<Owner, bool> flag(std::string_view key, bool Owner::*member,
                                  std::string_view doc) noexcept {
  return {key, member, 0, 1, "", doc, 1.0};
}

// Text (a name) or a path; read_fields resolves a path against the file that set it.
template <class Owner, class T>
constexpr Field<Owner, T> text(std::string_view key, T Owner::*member,
                               std::string_view doc) noexcept {
  return {key, member, 0, 0, "", doc, 1.0};
}

// A count that only grows; never read from YAML.
template <class Owner>
constexpr Field<Owner, std::uint64_t> counter(std::string_view key, std::uint64_t Owner::*member,
                                              std::string_view doc) noexcept {
  return {key, member, 0, 0, "", doc, 1.0};
}

// A key its section reads by hand (a list, a map, a name looked up): documented beside the
// declared fields.
struct ExtraKey {
  std::string_view key;
  std::string_view value;     // what it takes
  std::string_view fallback;  // what it is when absent
  std::string_view doc;
};

template <class Struct>
using fields_of = decltype(Struct::fields());

// Calls `visit(field)` for every declared field of `Struct`, in declaration order.
template <class Struct, class Visit>
constexpr void for_each_field(Visit&& visit) {
  std::apply([&](const auto&... field) { (visit(field), ...); }, Struct::fields());
}

// The value of `field` in `owner` as shown (stored / scale).
template <class F>
constexpr auto shown(const F& field, const typename F::owner_type& owner) noexcept {
  using T = typename F::value_type;
  if constexpr (std::is_floating_point_v<T>) {
    return field.of(owner) / field.scale;
  } else {
    return field.of(owner);
  }
}

// The number of fields, and whether a key is declared: for compile-time checks.
template <class Struct>
constexpr std::size_t field_count() noexcept {
  return std::tuple_size_v<fields_of<Struct>>;
}

template <class Struct>
constexpr bool has_field(std::string_view key) noexcept {
  bool found = false;
  for_each_field<Struct>([&](const auto& field) { found = found || field.key == key; });
  return found;
}

}  // namespace jointd::settings
