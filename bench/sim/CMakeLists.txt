find_package(mujoco CONFIG REQUIRED)

# The bench reads the sim backend's config parser and motor laws, so MuJoCo gets the same robot.
add_executable(sim_speed sim_speed.cpp)
target_link_libraries(sim_speed PRIVATE jointd_sim jointd_sim_mujoco mujoco::mujoco)
target_include_directories(sim_speed PRIVATE ${PROJECT_SOURCE_DIR}/sim_backend/src
                                             ${PROJECT_SOURCE_DIR}/sim_backend/mujoco)
target_compile_definitions(sim_speed PRIVATE JOINTD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
