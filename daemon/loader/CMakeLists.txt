# Loads controller plugins and handles their declared parameters; used by the daemon and tests.
# Never on the real-time path.
add_library(jointd_loader STATIC plugin_loader.cpp params.cpp param_policy.cpp describe.cpp)
target_include_directories(jointd_loader PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jointd_loader PUBLIC jointd_controller_abi PRIVATE fmt::fmt ${CMAKE_DL_LIBS})
