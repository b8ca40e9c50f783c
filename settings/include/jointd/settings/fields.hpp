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

#include <array>
#include <cstddef>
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
  bool required = false;   // a file must set it: it has no default (the simulated physics)
  bool above_min = false;  // min itself is refused: the range is (min, max]

  constexpr const T& of(const Owner& owner) const noexcept { return owner.*member; }
  constexpr T& of(Owner& owner) const noexcept { return owner.*member; }
};

// One of a few names, kept as the enumerator at the name's index.
template <class Owner, class E, std::size_t N>
struct Choice {
  using owner_type = Owner;
  using value_type = E;
  std::string_view key;
  E Owner::*member;
  std::array<std::string_view, N> names;
  std::string_view doc;
  bool required = false;
  std::string_view unit = {};

  constexpr const E& of(const Owner& owner) const noexcept { return owner.*member; }
  constexpr E& of(Owner& owner) const noexcept { return owner.*member; }
};

// A number (floating point or integer) within [min, max], shown in `unit`.
template <class Owner, class T>
constexpr Field<Owner, T> number(std::string_view key, T Owner::*member, double min, double max,
                                 std::string_view unit, std::string_view doc,
                                 double scale = 1.0) noexcept {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  return {key, member, min, max, unit, doc, scale, false, false};
}

// A number above 0 (0 itself refused), at most `max`.
template <class Owner, class T>
constexpr Field<Owner, T> positive(std::string_view key, T Owner::*member, double max,
                                   std::string_view unit, std::string_view doc) noexcept {
  static_assert(std::is_arithmetic_v<T> && !std::is_same_v<T, bool>);
  return {key, member, 0, max, unit, doc, 1.0, false, true};
}

// An enumerator named by `names` (in the enumeration's order).
template <class Owner, class E, std::size_t N>
constexpr Choice<Owner, E, N> choice(std::string_view key, E Owner::*member,
                                     const std::array<std::string_view, N>& names,
                                     std::string_view doc) noexcept {
  static_assert(std::is_enum_v<E>);
  return {key, member, names, doc, false, {}};
}

// The same field, required: a file without it is refused, naming what it expects.
template <class F>
constexpr F required(F field) noexcept {
  field.required = true;
  return field;
}

// The same field within [min, max] known only when reading (a board index below the boards).
template <class F>
constexpr F within(F field, double min, double max) noexcept {
  field.min = min;
  field.max = max;
  return field;
}

// A yes/no switch.
template <class Owner>
constexpr Field<Owner, bool> flag(std::string_view key, bool Owner::*member,
                                  std::string_view doc) noexcept {
  return {key, member, 0, 1, "", doc, 1.0, false, false};
}

// Text (a name) or a path; read_fields resolves a path against the file that set it.
template <class Owner, class T>
constexpr Field<Owner, T> text(std::string_view key, T Owner::*member,
                               std::string_view doc) noexcept {
  return {key, member, 0, 0, "", doc, 1.0, false, false};
}

// A count that only grows; never read from YAML.
template <class Owner>
constexpr Field<Owner, std::uint64_t> counter(std::string_view key, std::uint64_t Owner::*member,
                                              std::string_view doc) noexcept {
  return {key, member, 0, 0, "", doc, 1.0, false, false};
}

// A key its section reads by hand (a list, a map, a name looked up): documented beside the
// declared fields.
struct ExtraKey {
  std::string_view key;
  std::string_view value;     // what it takes
  std::string_view fallback;  // what it is when absent
  std::string_view doc;
};

// The declared fields of `Struct`: its static fields(), or for a struct whose header cannot
// include this one (the Simbody plant's C++17 parameters) a `declared_fields(const Struct*)`
// beside it, found by argument-dependent lookup.
template <class Struct>
constexpr auto fields_for() {
  if constexpr (requires { Struct::fields(); }) {
    return Struct::fields();
  } else {
    return declared_fields(static_cast<const Struct*>(nullptr));
  }
}

// A section with no declared fields, only keys read by hand (ExtraKey): for its reference.
struct NoFields {
  static constexpr auto fields() { return std::tuple{}; }
};

template <class Struct>
using fields_of = decltype(fields_for<Struct>());

// Calls `visit(field)` for every declared field of `Struct`, in declaration order.
template <class Struct, class Visit>
constexpr void for_each_field(Visit&& visit) {
  std::apply([&](const auto&... field) { (visit(field), ...); }, fields_for<Struct>());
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
