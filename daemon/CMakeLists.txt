# The daemon, one library a room (docs/architecture.md). Headers are included as "room/file.hpp"
# from this folder; which room may include which is what tests/architecture checks, and each
# library links only the rooms its table row names.
set(JOINTD_DAEMON_DIR ${CMAKE_CURRENT_SOURCE_DIR})

add_subdirectory(persist)
add_subdirectory(loader)
add_subdirectory(control)

# The trajectory generators of the 50 Hz task, pure functions of time, and the motion's sequencer;
# the gait's walking pattern (ZMP preview control), planned when its motion is loaded.
add_library(jointd_motion STATIC motion/motion.cpp motion/motion_sequencer.cpp
                                 motion/gait_plan.cpp motion/gait_motion.cpp)
target_include_directories(jointd_motion PUBLIC ${JOINTD_DAEMON_DIR})
target_link_libraries(jointd_motion PUBLIC jointd_settings_fields PRIVATE PkgConfig::FFTW3 PkgConfig::GSL)

# Balance from the feet's load cells: centre of pressure, support polygon, margin ([RT] after
# construction). Pure geometry over the HAL's types; the feet's kinematics comes in through an
# interface (daemon/kinematics implements it).
add_library(jointd_balance STATIC balance/balance_estimator.cpp balance/support_polygon.cpp)
target_include_directories(jointd_balance PUBLIC ${JOINTD_DAEMON_DIR})
target_link_libraries(jointd_balance PUBLIC jointd_hal jointd_settings_fields)

# The real-time loop: the tick, the controller instances, the learning supervisor, the small
# parts of the trajectory tick (cycle statistics, recovery blend, joint faults, stop ramp) and the
# timing of its stages. It knows the HAL's interface, the RT building blocks and the controller
# ABI, nothing of files or sockets.
add_library(jointd_loop STATIC
  core/balance_guard.cpp
  core/controller_instance.cpp
  core/gait_stabiliser.cpp
  core/control_loop.cpp
  core/cycle_statistics.cpp
  core/joint_faults.cpp
  core/learning_supervisor.cpp
  core/recovery_blend.cpp
  core/correction_handover.cpp
  core/motion_tables.cpp
  core/stop_ramp.cpp
  core/stage_timing.cpp
  core/streamed_setpoints.cpp)
target_include_directories(jointd_loop PUBLIC ${JOINTD_DAEMON_DIR})
target_link_libraries(jointd_loop PUBLIC jointd_hal jointd_rt jointd_controller_abi jointd_motion
                                  jointd_settings_fields jointd_balance)

add_subdirectory(live)

# Learned tables between the loop's learners and their files.
add_library(jointd_tables STATIC tables/learned_tables.cpp tables/periodic_saver.cpp)
target_link_libraries(jointd_tables PUBLIC jointd_loop PRIVATE jointd_persist fmt::fmt spdlog::spdlog)

# The YAML sections of the daemon (`daemon`, `motion`, `joints`), validated into the settings of
# the rooms that use them.
add_library(jointd_config STATIC config/daemon_config.cpp config/motion_file.cpp
                                 config/gait_file.cpp)
target_link_libraries(jointd_config PUBLIC
  jointd_settings jointd_hal jointd_loader jointd_loop jointd_motion jointd_control_server
  jointd_live jointd_balance jointd_kinematics)

# The control socket's methods over a running loop.
add_library(jointd_service STATIC
  service/joint_selector.cpp
  service/param_service.cpp
  service/table_service.cpp
  service/status_service.cpp
  service/drives_service.cpp
  service/stream_service.cpp
  service/daemon_service.cpp)
target_link_libraries(jointd_service PUBLIC jointd_loop jointd_tables jointd_control_protocol
                                     PRIVATE jointd_loader fmt::fmt)

# The process: phases of a run, signals, systemd, telemetry, the report.
add_library(jointd_app STATIC
  app/run_report.cpp
  app/telemetry_csv.cpp
  app/systemd_notify.cpp
  app/config_reference.cpp
  app/daemon_app.cpp
  app/fatal_signals.cpp
  app/real_time_policy.cpp
  app/journal_sink.cpp
  app/foxglove_parameters.cpp
  app/output_paths.cpp
  app/loop_log.cpp
  app/daemon_live_view.cpp
  app/daemon.cpp)
target_link_libraries(jointd_app PUBLIC
  jointd_config jointd_service jointd_tables jointd_loop jointd_loader jointd_control_server
  jointd_live jointd_rt jointd_settings jointd_balance jointd_kinematics
  PRIVATE jointd_persist fmt::fmt spdlog::spdlog nlohmann_json::nlohmann_json PkgConfig::SYSTEMD)
target_compile_definitions(jointd_app PRIVATE
  JOINTD_INSTALL_PLUGIN_DIR="${CMAKE_INSTALL_FULL_LIBDIR}/jointd/plugins")

# The HAL backends the daemon knows by name: the one place the backends are wired.
add_library(jointd_backends STATIC backends.cpp)
target_include_directories(jointd_backends PUBLIC ${JOINTD_DAEMON_DIR})
target_link_libraries(jointd_backends PUBLIC
  jointd_hal jointd_hal_mock jointd_sim jointd_sim_mujoco jointd_socketcan jointd_can_board_sim
  PRIVATE jointd_settings fmt::fmt)

add_executable(jointd jointd_main.cpp)
target_link_libraries(jointd PRIVATE jointd_app jointd_backends jointd_loader CLI11::CLI11 spdlog::spdlog)
install(TARGETS jointd RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})

# docs/configuration.md's reference block rewritten from `jointd --describe-config`; the test
# config_reference_docs fails while the two differ.
add_custom_target(config-reference
  COMMAND ${CMAKE_COMMAND} -DJOINTD=$<TARGET_FILE:jointd>
          -DDOC=${PROJECT_SOURCE_DIR}/docs/configuration.md -DMODE=update
          -P ${PROJECT_SOURCE_DIR}/scripts/config_reference.cmake
  DEPENDS jointd
  COMMENT "Writing the configuration reference into docs/configuration.md")

# docs/configuration.md's plugin parameter tables, from `jointd --plugin-reference` on the
# plugins this tree builds; the test plugin_reference_docs fails while the two differ.
set(JOINTD_PLUGIN_REFERENCE_ARGS
    -DBLOCK=plugin-reference -DGENERATOR=$<TARGET_FILE:jointd>
    "-DGENERATOR_ARGS=--plugin-reference ${JOINTD_PLUGIN_BUILD_DIR}"
    "-DSHOWN=jointd --plugin-reference build/release/plugins"
    -DDOC=${PROJECT_SOURCE_DIR}/docs/configuration.md)
set(JOINTD_PLUGIN_REFERENCE_ARGS ${JOINTD_PLUGIN_REFERENCE_ARGS} PARENT_SCOPE)  # tests/daemon's
add_custom_target(plugin-reference
  COMMAND ${CMAKE_COMMAND} ${JOINTD_PLUGIN_REFERENCE_ARGS} -DMODE=update
          -P ${PROJECT_SOURCE_DIR}/scripts/config_reference.cmake
  DEPENDS jointd jointd_fam jointd_ilc jointd_pi
  COMMENT "Writing the plugins' parameter tables into docs/configuration.md")

add_subdirectory(jointctl)

# The robot's link poses for the live view: the URDF's tree in orocos-kdl (Debian's
# liborocos-kdl-dev; ROS's kdl_parser would bring roscpp along, so the urdfdom model is mapped here).
find_package(orocos_kdl REQUIRED CONFIG)
add_library(jointd_kinematics STATIC kinematics/robot_model.cpp)
target_include_directories(jointd_kinematics PUBLIC ${JOINTD_DAEMON_DIR})
target_include_directories(jointd_kinematics PRIVATE ${orocos_kdl_INCLUDE_DIRS})
target_link_libraries(jointd_kinematics PUBLIC jointd_balance
                                        PRIVATE ${orocos_kdl_LIBRARIES} urdfdom::urdfdom_model fmt::fmt)
