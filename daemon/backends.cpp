#include "backends.hpp"

#include <jointd/can_board_sim/can_sim_backend.hpp>

#include <array>
#include <jointd/hal/mock_backend.hpp>
#include <jointd/settings/field_table.hpp>
#include <jointd/sim/foot_sensors.hpp>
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
  return settings::section_table<socketcan::HostSettings>(
             "hal.socketcan",
             "The CAN host of the `socketcan` and `can_sim` backends (docs/can-protocol.md).",
             kFeet) +
         settings::section_table<socketcan::FootBoardSettings>(
             "hal.socketcan.feet[]",
             "A foot sensor board (docs/can-protocol.md, \"Foot forces\"); with `can_sim`, the "
             "inner backend's foot of this name, with as many cells.",
             kCells) +
         settings::section_table<sim::FootSensorSettings>(
             "hal.sim.foot_sensors",
             "The simulated feet's load cells: a cell per contact sphere of each foot link, "
             "reading that sphere's normal force (docs/guroo-model.md).");
}

std::string backend_counter_reference() {
  return settings::counter_rows<socketcan::HostCounters>("backend.",
                                                         "the CAN host (socketcan, can_sim)");
}

}  // namespace jointd::app
