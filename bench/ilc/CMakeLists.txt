add_executable(ilc_bench ilc_bench.cpp)
target_link_libraries(ilc_bench PRIVATE jointd_ilc_core benchmark::benchmark)
