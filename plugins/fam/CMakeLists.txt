# The FAM algorithm as a plain library (tests and benchmarks use it directly) and as the plugin.
add_library(jointd_fam_core STATIC fam.cpp)
target_include_directories(jointd_fam_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jointd_fam_core PUBLIC jointd_controller_abi)
set_target_properties(jointd_fam_core PROPERTIES CXX_VISIBILITY_PRESET hidden)

jointd_add_controller_plugin(fam SOURCES fam_controller.cpp LIBS jointd_fam_core)
