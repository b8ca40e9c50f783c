# The control law and its parameter declarations, shared by the plugin, its tests and benchmarks.
add_library(jointd_pi_core STATIC pi_loop.cpp pi_params.cpp)
target_include_directories(jointd_pi_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jointd_pi_core PUBLIC jointd_controller_abi)
set_target_properties(jointd_pi_core PROPERTIES CXX_VISIBILITY_PRESET hidden)

jointd_add_controller_plugin(pi SOURCES pi_controller.cpp LIBS jointd_pi_core)
