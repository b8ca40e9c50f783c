// The control tests' robot: tests/control/configs/control_mock.yaml, the mock backend's crouch.
// For test sources only (JOINTD_SOURCE_DIR comes with jointd_add_test).
#pragma once

#include <cstddef>
#include <filesystem>

namespace jointd::test {

inline const std::filesystem::path kConfig =
    std::filesystem::path(JOINTD_SOURCE_DIR) / "tests/control/configs/control_mock.yaml";
inline constexpr std::size_t kTicksPerCycle = 500;  // the mock crouch's 2 s at 250 Hz

}  // namespace jointd::test
