// GuRoo's joint map (config/hal/guroo.yaml) on the mock plant, with the board protocol's sections
// set for a test, and small helpers shared by the CAN tests.
#pragma once

#include <yaml-cpp/yaml.h>
#include <jointd/hal/backend.hpp>
#include <jointd/hal/joint_map.hpp>

#include <filesystem>
#include <string>
#include <vector>

namespace jointd::can_test {

inline const std::string kGurooFile =
    (std::filesystem::path(JOINTD_SOURCE_DIR) / "config/hal/guroo.yaml").string();

// The `hal` section of guroo.yaml with `backend`, and `extra` (YAML of a map) merged in on top.
inline YAML::Node guroo_hal(const std::string& backend, const std::string& extra = "{}") {
  YAML::Node hal = YAML::Clone(YAML::LoadFile(kGurooFile)["hal"]);
  hal["backend"] = backend;
  // Absolute, so the section still names the model when a test writes it to another folder.
  hal["urdf"] =
      (std::filesystem::path(kGurooFile).parent_path() / hal["urdf"].as<std::string>()).string();
  const YAML::Node more = YAML::Load(extra);
  for (auto it = more.begin(); it != more.end(); ++it) hal[it->first.Scalar()] = it->second;
  return hal;
}

// Storage for one StateFrame of a backend.
struct Frame {
  explicit Frame(const hal::Backend& backend)
      : joints(backend.joints().size()), boards(backend.board_count()) {
    frame.joints = joints;
    frame.boards = boards;
  }
  std::vector<hal::JointState> joints;
  std::vector<hal::BoardHealth> boards;
  hal::StateFrame frame;
};

inline std::size_t joint_index(const hal::Backend& backend, const std::string& name) {
  for (std::size_t j = 0; j < backend.joints().size(); ++j) {
    if (backend.joints()[j].name == name) return j;
  }
  return backend.joints().size();
}

}  // namespace jointd::can_test
