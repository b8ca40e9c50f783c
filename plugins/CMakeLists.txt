# The controller seam: one C header (controller_abi.h) and a C++ adapter for plugin authors.
add_library(jointd_controller_abi INTERFACE)
target_include_directories(jointd_controller_abi INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/abi/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
install(DIRECTORY abi/include/jointd DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})

# jointd_add_controller_plugin(NAME SOURCES... LIBS...) builds jointd_<NAME>.so into the shared
# build plugin folder and installs it where the daemon looks for plugins by name.
function(jointd_add_controller_plugin name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  set(target jointd_${name})
  add_library(${target} MODULE ${ARG_SOURCES})
  target_link_libraries(${target} PRIVATE jointd_controller_abi ${ARG_LIBS})
  set_target_properties(${target} PROPERTIES
    PREFIX ""
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON
    LIBRARY_OUTPUT_DIRECTORY ${JOINTD_PLUGIN_BUILD_DIR})
  target_link_options(${target} PRIVATE -Wl,--no-undefined)
  install(TARGETS ${target} LIBRARY DESTINATION ${JOINTD_PLUGIN_INSTALL_DIR})
endfunction()

add_subdirectory(fam)
add_subdirectory(pi)
add_subdirectory(ilc)
