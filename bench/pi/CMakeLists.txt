add_executable(pi_bench pi_bench.cpp)
target_link_libraries(pi_bench PRIVATE jointd_pi_core jointd_loader benchmark::benchmark)
target_compile_definitions(pi_bench PRIVATE JOINTD_PLUGIN_BUILD_DIR="${JOINTD_PLUGIN_BUILD_DIR}")
add_dependencies(pi_bench jointd_pi)
