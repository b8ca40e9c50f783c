add_executable(tick_bench tick_bench.cpp)
target_link_libraries(tick_bench PRIVATE jointd_app jointd_backends benchmark::benchmark)
target_compile_definitions(tick_bench PRIVATE
  JOINTD_SOURCE_DIR="${PROJECT_SOURCE_DIR}" JOINTD_PLUGIN_BUILD_DIR="${JOINTD_PLUGIN_BUILD_DIR}")
add_dependencies(tick_bench jointd_fam jointd_pi)

add_executable(table_bench table_bench.cpp)
target_link_libraries(table_bench PRIVATE jointd_loader jointd_controller_abi benchmark::benchmark)
target_compile_definitions(table_bench PRIVATE JOINTD_PLUGIN_BUILD_DIR="${JOINTD_PLUGIN_BUILD_DIR}")
add_dependencies(table_bench jointd_fam jointd_ilc)

add_executable(kinematics_bench kinematics_bench.cpp)
target_link_libraries(kinematics_bench PRIVATE jointd_kinematics benchmark::benchmark)
target_compile_definitions(kinematics_bench PRIVATE JOINTD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
