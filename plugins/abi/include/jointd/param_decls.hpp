// A plugin's parameters, declared once and named by lookup at compile time. Declare them with
//
//   constexpr auto kParams = plugin::declare_params({{"alpha", JOINTD_PARAM_DOUBLE, ...}, ...});
//   constexpr std::size_t kAlpha = plugin::param_index(kParams, "alpha");
//
// so a position is derived from its declaration instead of kept in line with it by hand, and the
// count is the array's. Both run in the compiler: a name that is not declared, a name declared
// twice, a default outside its range or an enum whose range is not its choices fails the build,
// and the error's note names the problem (one of the functions below).
#pragma once

#include <jointd/controller_abi.h>

#include <array>
#include <cstddef>
#include <string_view>

namespace jointd::plugin {

// Deliberately neither constexpr nor defined: compile-time evaluation that reaches one fails, and
// the compiler's message names it.
void parameter_not_declared();
void parameter_declared_twice();
void default_outside_its_range();
void enum_range_is_not_its_choices();
void choice_not_declared();

// True when `enumerator` is the choice called `name` of a nullptr-terminated choices array: a
// plugin that casts an enum parameter's value to its own enum asserts the two orders agree.
template <class Enum>
consteval bool choice_is(const char* const* choices, std::string_view name, Enum enumerator) {
  for (std::size_t i = 0; choices[i] != nullptr; ++i) {
    if (name == choices[i]) return i == static_cast<std::size_t>(enumerator);
  }
  choice_not_declared();
  return false;
}

// The max_value of an enum parameter: the index of its last choice.
consteval double last_choice(const char* const* choices) {
  std::size_t count = 0;
  while (choices[count] != nullptr) ++count;
  return static_cast<double>(count - 1);
}

// The declarations as an array, after the checks above; the parameter count is the array's.
template <std::size_t N>
consteval std::array<jointd_param_decl, N> declare_params(const jointd_param_decl (&decls)[N]) {
  static_assert(N <= JOINTD_MAX_PARAMS, "more parameters than the ABI allows");
  for (std::size_t i = 0; i < N; ++i) {
    const jointd_param_decl& d = decls[i];
    for (std::size_t j = 0; j < i; ++j) {
      if (std::string_view(d.name) == decls[j].name) parameter_declared_twice();
    }
    const bool auto_default =
        (d.flags & JOINTD_PARAM_AUTO) != 0u && d.default_value == JOINTD_PARAM_AUTO_VALUE;
    if (!auto_default && !(d.min_value <= d.default_value && d.default_value <= d.max_value)) {
      default_outside_its_range();
    }
    if (d.type == JOINTD_PARAM_ENUM &&
        (d.choices == nullptr || d.min_value != 0 || d.max_value != last_choice(d.choices))) {
      enum_range_is_not_its_choices();
    }
  }
  return std::to_array(decls);
}

// Position of the parameter called `name`, for indexing the values configure receives.
template <std::size_t N>
consteval std::size_t param_index(const std::array<jointd_param_decl, N>& decls,
                                  std::string_view name) {
  for (std::size_t i = 0; i < N; ++i) {
    if (name == decls[i].name) return i;
  }
  parameter_not_declared();
  return N;
}

// Every parameter at its declared default, in declaration order.
template <std::size_t N>
constexpr std::array<double, N> default_values(const std::array<jointd_param_decl, N>& decls) {
  std::array<double, N> values{};
  for (std::size_t i = 0; i < N; ++i) values[i] = decls[i].default_value;
  return values;
}

}  // namespace jointd::plugin
