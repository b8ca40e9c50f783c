#include "backends.hpp"

#include <jointd/can_board_sim/board_simulator.hpp>
#include <jointd/can_board_sim/can_sim_backend.hpp>

#include <array>
#include <jointd/hal/joint_map.hpp>
#include <jointd/hal/mock_backend.hpp>
#include <jointd/settings/field_table.hpp>
#include <jointd/sim/mujoco_backend.hpp>
#include <jointd/sim/sim_backend.hpp>
#include <jointd/socketcan/socketcan_backend.hpp>

namespace jointd::app {

const hal::Registry& backend_registry() {
  static const hal::Registry registry = [] {
    hal::Registry r;
    r.add("mock", [] { return hal::make_mock_backend(); });
    r.add("sim", [] { return sim::make_sim_backend(); });
    r.add("mujoco", [] { return sim::make_mujoco_backend(); });
    r.add("socketcan", [] { return socketcan::make_socketcan_backend(); });
    r.add("can_sim", [] { return can_board_sim::make_can_sim_backend(backend_registry()); });
    return r;
  }();
  return registry;
}

std::string backend_config_reference() {
  static constexpr std::array kFeet{socketcan::kFeetKey};
  static constexpr std::array kCells{socketcan::kFootCellsKey};
  return settings::section_table<hal::HalConfig>(
             "hal",
             "The robot's joints and boards and the backend that drives them; each backend "
             "reads its own section below.",
             hal::kHalExtraKeys) +
         settings::section_table<hal::JointInfo>(
             "hal.joints[]",
             "A joint of the map. A DC-motor board drives channels 0..2, a servo board 0..5 "
             "(GuRoo's board 5 drives the six arm servos); a board drives one kind of actuator.",
             hal::kJointExtraKeys) +
         settings::section_table<hal::MockSettings>(
             "hal.mock",
             "The `mock` backend: joints without physics, each following its command through a "
             "first-order lag, for tests.",
             hal::kMockExtraKeys) +
         settings::section_table<can_board_sim::BoardSettings>(
             "hal.can_sim",
             "The `can_sim` backend: GuRoo's motor boards simulated over the board protocol, "
             "driving an inner backend as their plant (docs/can-protocol.md).") +
         settings::section_table<socketcan::HostSettings>(
             "hal.socketcan",
             "The CAN host of the `socketcan` and `can_sim` backends (docs/can-protocol.md).",
             kFeet) +
         settings::section_table<socketcan::FootBoardSettings>(
             "hal.socketcan.feet[]",
             "A foot sensor board (docs/can-protocol.md, \"Foot forces\"); with `can_sim`, the "
             "inner backend's foot of this name, with as many cells.",
             kCells) +
         sim::config_reference();
}

std::string backend_counter_reference() {
  return settings::counter_rows<socketcan::HostCounters>("backend.",
                                                         "the CAN host (socketcan, can_sim)");
}

}  // namespace jointd::app
