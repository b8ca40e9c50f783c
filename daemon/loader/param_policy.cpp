#include "param_policy.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <charconv>
#include <cmath>

namespace jointd::loader {
namespace {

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

ParamVerdict accept(double value) {
  return {value, ParamRule::kNone, {}};
}

bool is_whole(double value) {
  return value == std::trunc(value);
}

// The type rule for a number: why it is not a value of its declared type, "" when it is.
std::string type_problem(const jointd_param_decl& p, double value) {
  if (!std::isfinite(value)) return fmt::format("{} is not a finite number", value);
  switch (p.type) {
    case JOINTD_PARAM_BOOL:
      if (value != 0.0 && value != 1.0) return fmt::format("{} is not a bool; use 0 or 1", value);
      break;
    case JOINTD_PARAM_ENUM:
      // An enum's range is its choices, so an index outside them is a type error.
      if (!is_whole(value) || value < p.min_value || value > p.max_value) {
        return fmt::format("{} is not a choice index in [0, {}] ({})", value, p.max_value,
                           param_choice_list(p));
      }
      break;
    case JOINTD_PARAM_INT:
      if (!is_whole(value)) return fmt::format("{} is not a whole number", value);
      break;
    case JOINTD_PARAM_DOUBLE:
      break;
  }
  return {};
}

std::string unit_suffix(const jointd_param_decl& p) {
  return *p.unit == '\0' ? std::string() : fmt::format(" {}", p.unit);
}

}  // namespace

std::size_t param_choice_count(const jointd_param_decl& decl) {
  return static_cast<std::size_t>(decl.max_value) + 1;
}

std::string param_choice_list(const jointd_param_decl& decl, std::string_view quote) {
  std::string list;
  for (std::size_t i = 0; i < param_choice_count(decl); ++i) {
    list += fmt::format("{}{}{}{}", i == 0 ? "" : ", ", quote, decl.choices[i], quote);
  }
  return list;
}

ParamPolicy::ParamPolicy(const jointd_controller_descriptor& descriptor, std::size_t index)
    : descriptor_(descriptor), decl_(descriptor.params[index]) {}

ParamVerdict ParamPolicy::admit(std::string_view text, ParamChange when,
                                std::optional<double> configured) const {
  if (ParamVerdict runtime = check_runtime(when); !runtime.admitted()) return runtime;
  ParamVerdict parsed = parse(text);
  if (!parsed.admitted()) return parsed;
  return check_value(parsed.value, when, configured);
}

ParamVerdict ParamPolicy::admit(double value, ParamChange when,
                                std::optional<double> configured) const {
  if (ParamVerdict runtime = check_runtime(when); !runtime.admitted()) return runtime;
  return check_value(value, when, configured);
}

bool param_is_auto(const jointd_param_decl& decl, double value) {
  return (decl.flags & JOINTD_PARAM_AUTO) != 0u && value == JOINTD_PARAM_AUTO_VALUE;
}

ParamVerdict ParamPolicy::refuse(ParamRule rule, std::string_view why) const {
  return {0.0, rule, fmt::format("{}.{}: {}", descriptor_.name, decl_.name, why)};
}

ParamVerdict ParamPolicy::check_runtime(ParamChange when) const {
  if (when == ParamChange::kWhileActive && (decl_.flags & JOINTD_PARAM_RUNTIME) == 0u) {
    return {0.0, ParamRule::kRuntime,
            fmt::format("{}.{} cannot change while the controller runs; it takes effect at "
                        "configure",
                        descriptor_.name, decl_.name)};
  }
  return {};
}

ParamVerdict ParamPolicy::parse(std::string_view raw) const {
  const std::string_view text = trimmed(raw);
  if ((decl_.flags & JOINTD_PARAM_AUTO) != 0u && text == "auto") {
    return accept(JOINTD_PARAM_AUTO_VALUE);
  }
  switch (decl_.type) {
    case JOINTD_PARAM_BOOL:
      if (text == "1" || equals_ignoring_case(text, "true")) return accept(1.0);
      if (text == "0" || equals_ignoring_case(text, "false")) return accept(0.0);
      return refuse(ParamRule::kType,
                    fmt::format("\"{}\" is not a bool; use true, false, 1 or 0", text));
    case JOINTD_PARAM_ENUM:
      for (std::size_t i = 0; i < param_choice_count(decl_); ++i) {
        if (text == decl_.choices[i]) return accept(static_cast<double>(i));
      }
      return refuse(ParamRule::kType,
                    fmt::format("\"{}\" is not one of {}", text, param_choice_list(decl_)));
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
    return refuse(ParamRule::kType,
                  fmt::format("\"{}\" is not a number{}", text,
                              (decl_.flags & JOINTD_PARAM_AUTO) != 0u ? " or auto" : ""));
  }
  return accept(value);
}

ParamVerdict ParamPolicy::check_value(double value, ParamChange when,
                                      std::optional<double> configured) const {
  if (param_is_auto(decl_, value)) return accept(value);
  if (const std::string problem = type_problem(decl_, value); !problem.empty()) {
    return refuse(ParamRule::kType, problem);
  }
  // A bool's and an enum's range is their type: checked above.
  const bool numeric = decl_.type == JOINTD_PARAM_DOUBLE || decl_.type == JOINTD_PARAM_INT;
  if (numeric && (value < decl_.min_value || value > decl_.max_value)) {
    return refuse(ParamRule::kRange, fmt::format("{} is outside [{}, {}]{}", value, decl_.min_value,
                                                 decl_.max_value, unit_suffix(decl_)));
  }
  if (when == ParamChange::kWhileActive && configured && (decl_.flags & JOINTD_PARAM_LIMIT) != 0u &&
      value > *configured) {
    return refuse(ParamRule::kLimit,
                  fmt::format("{} would loosen the configured limit {}{}; a limit may only be "
                              "tightened at runtime",
                              value, *configured, unit_suffix(decl_)));
  }
  return accept(value);
}

}  // namespace jointd::loader
