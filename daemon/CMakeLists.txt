# daemon
add_subdirectory(rt)
add_subdirectory(persist)
add_subdirectory(loader)
add_subdirectory(control)

# Everything of the daemon but main(): tests run the loop and the whole daemon in-process.
add_library(jointd_core STATIC
  config/document.cpp
  config/daemon_config.cpp
  motion/motion.cpp
  core/controller_instance.cpp
  core/control_loop.cpp
  core/learning_supervisor.cpp
  app/run_report.cpp
  app/telemetry_csv.cpp
  app/systemd_notify.cpp
  app/learned_tables.cpp
  control/daemon_service.cpp
  app/daemon_app.cpp)
target_include_directories(jointd_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jointd_core PUBLIC
  jointd_hal jointd_rt jointd_loader jointd_persist jointd_controller_abi jointd_control_server
  yaml-cpp fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json PkgConfig::SYSTEMD)
target_compile_definitions(jointd_core PRIVATE
  JOINTD_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/jointd/plugins")

# The HAL backends the daemon knows by name.
add_library(jointd_backends STATIC backends.cpp)
target_include_directories(jointd_backends PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jointd_backends PUBLIC
  jointd_hal jointd_sim jointd_socketcan jointd_can_board_sim)

add_executable(jointd jointd_main.cpp)
target_link_libraries(jointd PRIVATE jointd_core jointd_backends CLI11::CLI11)
install(TARGETS jointd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

add_subdirectory(jointctl)
