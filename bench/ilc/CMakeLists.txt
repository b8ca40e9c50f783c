add_executable(ilc_bench ilc_bench.cpp)
target_link_libraries(ilc_bench PRIVATE jointd_ilc_core benchmark::benchmark)

# The parameter sweeps of docs/ilc.md, on the test plant the ILC's tests use.
add_executable(ilc_plant_sweep ilc_plant_sweep.cpp)
target_link_libraries(ilc_plant_sweep PRIVATE jointd_ilc_core)
target_include_directories(ilc_plant_sweep PRIVATE
  ${PROJECT_SOURCE_DIR}/tests/ilc ${PROJECT_SOURCE_DIR}/tests/support)
