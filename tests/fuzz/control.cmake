# The control socket's request parser and dispatcher with every daemon method, over the real
# control loop on the mock backend with the FAM and PI plugins (tests/control/local_daemon.hpp).
# Included by this folder's CMakeLists.txt: the same clang, sanitizers and flags as its targets.
find_package(fmt REQUIRED CONFIG)
find_package(spdlog REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(Boost 1.74 REQUIRED CONFIG)
find_package(urdfdom REQUIRED CONFIG)
find_package(orocos_kdl REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)
pkg_check_modules(FFTW3 REQUIRED IMPORTED_TARGET fftw3)  # Boost.Math's interpolant of motion files
pkg_check_modules(GSL REQUIRED IMPORTED_TARGET gsl)  # the time-stamped keyframes' spline

set(daemon ${JOINTD_ROOT}/daemon)
# Every source of the rooms the daemon is made of (docs/architecture.md), found by folder so that a
# file added to a room is fuzzed without a list here to keep in step.
file(GLOB fuzz_daemon_sources CONFIGURE_DEPENDS
  ${JOINTD_ROOT}/rt/*.cpp ${JOINTD_ROOT}/settings/*.cpp
  ${daemon}/persist/*.cpp ${daemon}/loader/*.cpp ${daemon}/config/*.cpp ${daemon}/motion/*.cpp
  ${daemon}/balance/*.cpp ${daemon}/core/*.cpp ${daemon}/tables/*.cpp ${daemon}/control/*.cpp
  ${daemon}/service/*.cpp ${daemon}/live/*.cpp ${daemon}/kinematics/*.cpp ${daemon}/app/*.cpp)
add_library(fuzz_daemon STATIC ${fuzz_daemon_sources}
  ${JOINTD_ROOT}/hal/arming.cpp ${JOINTD_ROOT}/hal/registry.cpp ${JOINTD_ROOT}/hal/joint_map.cpp
  ${JOINTD_ROOT}/hal/mock_backend.cpp
  ${JOINTD_ROOT}/tests/control/local_daemon.cpp)
target_include_directories(fuzz_daemon PUBLIC
  ${daemon} ${JOINTD_ROOT}/rt/include ${JOINTD_ROOT}/settings/include ${daemon}/persist/include
  ${daemon}/loader
  ${JOINTD_ROOT}/hal/include ${JOINTD_ROOT}/plugins/abi/include ${JOINTD_ROOT}/tests/control)
target_include_directories(fuzz_daemon PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(fuzz_daemon PUBLIC
  yaml-cpp fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json Boost::headers PkgConfig::SYSTEMD
  PkgConfig::FFTW3
  PkgConfig::GSL
  urdfdom::urdfdom_model ${orocos_kdl_LIBRARIES} Threads::Threads ${CMAKE_DL_LIBS})

# The plugins the daemon loads by name, instrumented too; a shared object gets no libFuzzer main.
set(JOINTD_FUZZ_PLUGIN_DIR ${CMAKE_BINARY_DIR}/plugins)
function(fuzz_plugin name)
  add_library(jointd_${name} MODULE ${ARGN})
  target_include_directories(jointd_${name} PRIVATE ${JOINTD_ROOT}/plugins/abi/include
                                                    ${JOINTD_ROOT}/plugins/${name})
  # Instrumented by the folder's compile options; linked without libFuzzer's runtime.
  set_property(TARGET jointd_${name} PROPERTY LINK_OPTIONS -fsanitize=address,undefined)
  set_target_properties(jointd_${name} PROPERTIES PREFIX "" CXX_VISIBILITY_PRESET hidden
                                                  LIBRARY_OUTPUT_DIRECTORY ${JOINTD_FUZZ_PLUGIN_DIR})
endfunction()
fuzz_plugin(fam ${JOINTD_ROOT}/plugins/fam/fam.cpp ${JOINTD_ROOT}/plugins/fam/fam_controller.cpp)
fuzz_plugin(pi ${JOINTD_ROOT}/plugins/pi/pi_loop.cpp ${JOINTD_ROOT}/plugins/pi/pi_params.cpp
               ${JOINTD_ROOT}/plugins/pi/pi_controller.cpp)

add_executable(control_request_fuzz control_request_fuzz.cpp)
target_link_libraries(control_request_fuzz PRIVATE fuzz_daemon)
target_compile_definitions(control_request_fuzz PRIVATE
  JOINTD_SOURCE_DIR="${JOINTD_ROOT}" JOINTD_FUZZ_PLUGIN_DIR="${JOINTD_FUZZ_PLUGIN_DIR}")
add_dependencies(control_request_fuzz jointd_fam jointd_pi)
