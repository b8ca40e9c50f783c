add_executable(rt_bench rt_bench.cpp)
target_link_libraries(rt_bench PRIVATE jointd_rt jointd_controller_abi benchmark::benchmark)
