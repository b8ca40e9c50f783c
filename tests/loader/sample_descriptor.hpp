// An in-process descriptor with one parameter of each type, for the descriptor checks and the
// parameter helper. Tests copy it and spoil one field at a time.
#pragma once

#include <jointd/controller_abi.h>

#include <array>

#include "test_plugins/minimal_controller.hpp"

namespace jointd::test {

inline constexpr const char* kSampleModes[] = {"slow", "fast", nullptr};

inline constexpr std::array<jointd_param_decl, 4> kSampleParams{{
    {"gain", JOINTD_PARAM_DOUBLE, "V/(rad/s)", 0.0, 100.0, 10.0, "proportional gain | escaped",
     nullptr, JOINTD_PARAM_RUNTIME},
    {"queue_ticks", JOINTD_PARAM_INT, "ticks", 0.0, 50.0, 12.0, "queue length", nullptr, 0},
    {"frozen", JOINTD_PARAM_BOOL, "", 0.0, 1.0, 0.0, "freeze learning", nullptr,
     JOINTD_PARAM_RUNTIME},
    {"mode", JOINTD_PARAM_ENUM, "", 0.0, 1.0, 1.0, "update rule", kSampleModes,
     JOINTD_PARAM_RUNTIME},
}};

// Holds its own copy of the parameters so a test can spoil one.
struct SampleDescriptor {
  std::array<jointd_param_decl, 4> params = kSampleParams;
  jointd_controller_descriptor descriptor = minimal_descriptor("sample", params.data(), 4);

  SampleDescriptor() = default;
  SampleDescriptor(const SampleDescriptor&) = delete;
  SampleDescriptor& operator=(const SampleDescriptor&) = delete;
};

}  // namespace jointd::test
