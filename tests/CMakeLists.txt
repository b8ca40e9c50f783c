include(GoogleTest)
set(JOINTD_TEST_SUPPORT_DIR ${CMAKE_CURRENT_SOURCE_DIR}/support)

# jointd_add_test(NAME SOURCES... LIBS...): one GoogleTest binary, each test registered with ctest.
function(jointd_add_test name)
  cmake_parse_arguments(ARG "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${ARG_SOURCES})
  target_link_libraries(${name} PRIVATE ${ARG_LIBS} GTest::gtest GTest::gtest_main)
  target_include_directories(${name} PRIVATE ${JOINTD_TEST_SUPPORT_DIR})
  target_compile_definitions(${name} PRIVATE
    JOINTD_PLUGIN_BUILD_DIR="${JOINTD_PLUGIN_BUILD_DIR}"
    JOINTD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60)
endfunction()

add_subdirectory(support)
add_subdirectory(fam)
add_subdirectory(pi)
add_subdirectory(loader)
add_subdirectory(rt)
add_subdirectory(persist)
add_subdirectory(daemon)
add_subdirectory(hal)
add_subdirectory(sim)
add_subdirectory(ilc)
add_subdirectory(experiments)
add_subdirectory(can)
add_subdirectory(control)
add_subdirectory(vcan)
