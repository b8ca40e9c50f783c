// The PI controller's declared parameters and their mapping onto PiSettings. The declarations are
// the single source for validation, defaults and the generated parameter table.
#pragma once

#include <jointd/controller_abi.h>

#include <cstddef>
#include <span>

#include "pi_loop.hpp"

namespace jointd::pi {

// Positions in the parameter vector (declaration order).
enum PiParam : std::size_t {
  kKp,
  kKi,
  kOutputLimit,
  kAntiWindup,
  kTrackingGain,
  kPiParamCount,
};

std::span<const jointd_param_decl> pi_param_decls() noexcept;

// values: kPiParamCount entries within their declared ranges (checked by the plugin adapter).
PiSettings pi_settings_from(std::span<const double> values) noexcept;

}  // namespace jointd::pi
