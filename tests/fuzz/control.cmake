# The control socket's request parser and dispatcher with every daemon method, over the real
# control loop on the mock backend with the FAM and PI plugins (tests/control/local_daemon.hpp).
# Included by this folder's CMakeLists.txt: the same clang, sanitizers and flags as its targets.
find_package(fmt REQUIRED CONFIG)
find_package(spdlog REQUIRED CONFIG)
find_package(nlohmann_json 3 REQUIRED CONFIG)
find_package(Boost 1.74 REQUIRED CONFIG)
find_package(PkgConfig REQUIRED)
pkg_check_modules(SYSTEMD REQUIRED IMPORTED_TARGET libsystemd)

set(daemon ${JOINTD_ROOT}/daemon)
add_library(fuzz_daemon STATIC
  ${JOINTD_ROOT}/hal/registry.cpp ${JOINTD_ROOT}/settings/config_source.cpp
  ${JOINTD_ROOT}/settings/config_reader.cpp ${JOINTD_ROOT}/settings/document.cpp
  ${JOINTD_ROOT}/hal/joint_map.cpp
  ${JOINTD_ROOT}/hal/mock_backend.cpp
  ${JOINTD_ROOT}/rt/latency_histogram.cpp ${JOINTD_ROOT}/rt/loop_clock.cpp
  ${JOINTD_ROOT}/rt/rt_thread.cpp
  ${daemon}/persist/atomic_file.cpp
  ${daemon}/loader/plugin_loader.cpp ${daemon}/loader/params.cpp ${daemon}/loader/param_policy.cpp
  ${daemon}/config/daemon_config.cpp ${daemon}/motion/motion.cpp
  ${daemon}/core/controller_instance.cpp ${daemon}/core/control_loop.cpp
  ${daemon}/core/learning_supervisor.cpp
  ${daemon}/app/run_report.cpp ${daemon}/app/telemetry_csv.cpp ${daemon}/app/systemd_notify.cpp
  ${daemon}/tables/learned_tables.cpp ${daemon}/app/daemon_app.cpp
  ${daemon}/control/json_rpc.cpp ${daemon}/control/dispatcher.cpp ${daemon}/control/server.cpp
  ${daemon}/service/joint_selector.cpp ${daemon}/service/param_service.cpp
  ${daemon}/service/table_service.cpp ${daemon}/service/status_service.cpp
  ${daemon}/service/daemon_service.cpp
  ${JOINTD_ROOT}/tests/control/local_daemon.cpp)
target_include_directories(fuzz_daemon PUBLIC
  ${daemon} ${JOINTD_ROOT}/rt/include ${JOINTD_ROOT}/settings/include ${daemon}/persist/include
  ${daemon}/loader
  ${JOINTD_ROOT}/hal/include ${JOINTD_ROOT}/plugins/abi/include ${JOINTD_ROOT}/tests/control)
target_link_libraries(fuzz_daemon PUBLIC
  yaml-cpp fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json Boost::headers PkgConfig::SYSTEMD
  Threads::Threads ${CMAKE_DL_LIBS})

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
