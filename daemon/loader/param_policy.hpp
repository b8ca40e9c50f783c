// Every rule a controller parameter's value must keep, in one place for the YAML (at configure)
// and the control socket (while the controller runs):
//   runtime  while running, only a JOINTD_PARAM_RUNTIME parameter changes;
//   type     text parses as the declared type (a number, true/false/1/0, a choice name, `auto`
//            for a JOINTD_PARAM_AUTO parameter), a number
//            is finite, whole for an int, 0 or 1 for a bool, a choice index for an enum;
//   range    within the declared [min, max];
//   limit    while running, a JOINTD_PARAM_LIMIT parameter never rises above the value it was
//            configured with (it may only be lowered).
// They are checked in that order and the first one broken is the answer. Pure: no loop, no I/O.
#pragma once

#include <jointd/controller_abi.h>

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>

namespace jointd::loader {

// kWhileActive: the controller runs, so the runtime and limit rules apply too.
enum class ParamChange { kAtConfigure, kWhileActive };

enum class ParamRule { kNone, kRuntime, kType, kRange, kLimit };

struct ParamVerdict {
  double value = 0.0;                   // the value to store, when admitted
  ParamRule broken = ParamRule::kNone;  // the first rule the value breaks
  std::string problem;                  // "<controller>.<param>: why", "" when admitted

  bool admitted() const noexcept { return broken == ParamRule::kNone; }
};

// The rules of one declared parameter (descriptor.params[index]).
class ParamPolicy {
 public:
  ParamPolicy(const jointd_controller_descriptor& descriptor, std::size_t index);

  // `configured` is the value the config gave the parameter, which a limit set while the
  // controller runs may not exceed; without it the limit rule is not checked.
  [[nodiscard]] ParamVerdict admit(std::string_view text, ParamChange when,
                                   std::optional<double> configured = std::nullopt) const;
  // The same from a number: an enum takes its choice index, a bool 0 or 1.
  [[nodiscard]] ParamVerdict admit(double value, ParamChange when,
                                   std::optional<double> configured = std::nullopt) const;

 private:
  ParamVerdict refuse(ParamRule rule, std::string_view why) const;
  ParamVerdict check_runtime(ParamChange when) const;
  ParamVerdict parse(std::string_view text) const;
  ParamVerdict check_value(double value, ParamChange when, std::optional<double> configured) const;

  const jointd_controller_descriptor& descriptor_;
  const jointd_param_decl& decl_;
};

// The value is the parameter's `auto` (JOINTD_PARAM_AUTO: the controller measures it).
bool param_is_auto(const jointd_param_decl& decl, double value);
// An enum's choices: validated descriptors have min_value 0 and max_value count − 1.
std::size_t param_choice_count(const jointd_param_decl& decl);
// "a, b, c" of an enum's choice names, each between `quote`s.
std::string param_choice_list(const jointd_param_decl& decl, std::string_view quote = "");

}  // namespace jointd::loader
