# Replaces global operator new/delete: link it only into test binaries. Under ASan the sanitizer
# owns the allocator, so the counting tests are built only without it.
if(NOT JOINTD_SANITIZE)
  add_library(jointd_allocation_counter OBJECT allocation_counter.cpp)
  target_include_directories(jointd_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
endif()

# A controller that only takes time (slow_controller.cpp), as jointd_slow.so in a folder of its own
# that the tests of the stage timing search first (--plugin-dir); never installed.
add_library(jointd_slow_controller MODULE slow_controller.cpp)
target_link_libraries(jointd_slow_controller PRIVATE jointd_controller_abi)
set_target_properties(jointd_slow_controller PROPERTIES
  PREFIX ""
  OUTPUT_NAME jointd_slow
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/slow-plugins)
set(JOINTD_SLOW_PLUGIN_DIR ${CMAKE_CURRENT_BINARY_DIR}/slow-plugins PARENT_SCOPE)
