// Generic handling of a controller's declared parameters: defaults, setting by name from YAML text
// or a number (validated by the one policy, param_policy.hpp), display, and the Markdown table for
// the docs. Works for any descriptor, so no controller needs its own validation or documentation
// code. Errors name the parameter as "<controller>.<param>" and say what would be accepted; the
// caller adds where the value came from (file:line:column, request id).
#pragma once

#include <jointd/controller_abi.h>

#include <cstddef>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "param_policy.hpp"

namespace jointd::loader {

// Declaration order, as configure and set_params expect them.
std::vector<double> default_param_values(const jointd_controller_descriptor& descriptor);

std::optional<std::size_t> find_param(const jointd_controller_descriptor& descriptor,
                                      std::string_view name);

// Stores the value into values[index of name] and returns "", or leaves values alone and returns
// why, e.g. "pi.kp: 120 is outside [0, 100] V/(rad/s)". Text is a number for double and int, true,
// false, 1 or 0 for bool, a choice name for enum. values.size() must equal the param_count.
// kWhileActive refuses parameters without JOINTD_PARAM_RUNTIME (the policy's rules, less the limit:
// the configured value is the socket's to know).
[[nodiscard]] std::string set_param(const jointd_controller_descriptor& descriptor,
                                    std::span<double> values, std::string_view name,
                                    std::string_view text,
                                    ParamChange when = ParamChange::kAtConfigure);
// The same from a number: an enum takes its choice index, a bool 0 or 1.
[[nodiscard]] std::string set_param(const jointd_controller_descriptor& descriptor,
                                    std::span<double> values, std::string_view name, double value,
                                    ParamChange when = ParamChange::kAtConfigure);

// "double", "int", "bool" or "enum".
const char* param_type_name(jointd_param_type type);

// A value as a person writes it: "10", "0.25", "true", "back_calculation".
std::string format_param_value(const jointd_param_decl& decl, double value);

// One row per parameter: name, type, unit, range, default, runtime, doc.
std::string param_table_markdown(const jointd_controller_descriptor& descriptor);

}  // namespace jointd::loader
