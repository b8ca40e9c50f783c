# The simulated GuRoo behind the HAL. jointd_sim_core is what every engine shares: the robot's
# description and `hal.sim`, the actuator laws, the boards' firmware, the load cells and the
# simulator around a Plant (src/simulator.hpp). jointd_sim is the `sim` backend on Simbody; the
# `mujoco` backend is mujoco/.
#
# Debian's Simbody 3.7 is built without NDEBUG and its headers change class layout under it, and
# they do not compile as C++20 (ambiguous rewritten operator==). So the one file that includes
# them, src/plant.cpp, is its own C++17 object library built with -UNDEBUG; the public header has
# no Simbody types, so nothing outside needs to care.
find_library(JOINTD_TINYXML_LIBRARY tinyxml REQUIRED)

add_library(jointd_sim_core STATIC
  src/board_firmware.cpp
  src/load_cells.cpp
  src/robot_description.cpp
  src/sim_backend.cpp
  src/sim_config.cpp)
target_include_directories(jointd_sim_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include
                                           PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(jointd_sim_core PUBLIC jointd_hal
                                      PRIVATE jointd_hal_joint_map fmt::fmt urdfdom::urdfdom_model
                                              ${JOINTD_TINYXML_LIBRARY})

add_library(jointd_sim_plant OBJECT src/plant.cpp src/simbody_model.cpp)
set_target_properties(jointd_sim_plant PROPERTIES CXX_STANDARD 17)
target_compile_options(jointd_sim_plant PRIVATE -UNDEBUG)
target_link_libraries(jointd_sim_plant PRIVATE SimTKsimbody)

add_library(jointd_sim STATIC src/simbody_backend.cpp)
target_include_directories(jointd_sim PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(jointd_sim PUBLIC jointd_sim_core
                                 PRIVATE jointd_sim_plant SimTKsimbody)

add_subdirectory(mujoco)
