# The ILC algorithm as a plain library (tests and benchmarks use it directly) and as the plugin.
# It shares the phase axis and delay line of plugins/abi with FAM.
add_library(jointd_ilc_core STATIC ilc.cpp)
target_include_directories(jointd_ilc_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jointd_ilc_core PUBLIC jointd_controller_abi)
set_target_properties(jointd_ilc_core PROPERTIES CXX_VISIBILITY_PRESET hidden)

jointd_add_controller_plugin(ilc SOURCES ilc_controller.cpp LIBS jointd_ilc_core)
