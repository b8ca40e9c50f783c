# The `mujoco` backend: the simulator of jointd_sim_core around MuJoCo 2.2 (Debian's libmujoco-dev).
find_package(mujoco CONFIG REQUIRED)

add_library(jointd_sim_mujoco STATIC mujoco_backend.cpp mujoco_model.cpp mujoco_plant.cpp)
target_include_directories(jointd_sim_mujoco PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(jointd_sim_mujoco PUBLIC jointd_sim_core PRIVATE mujoco::mujoco)
