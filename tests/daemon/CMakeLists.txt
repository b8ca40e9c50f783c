jointd_add_test(motion_test SOURCES motion_test.cpp LIBS jointd_motion)
jointd_add_test(motion_sequencer_test SOURCES motion_sequencer_test.cpp LIBS jointd_motion)
jointd_add_test(recovery_blend_test SOURCES recovery_blend_test.cpp LIBS jointd_loop)
jointd_add_test(cycle_statistics_test SOURCES cycle_statistics_test.cpp LIBS jointd_loop)
jointd_add_test(stop_ramp_test SOURCES stop_ramp_test.cpp LIBS jointd_loop)
jointd_add_test(setpoint_law_test SOURCES setpoint_law_test.cpp LIBS jointd_loop)
jointd_add_test(run_report_test SOURCES run_report_test.cpp LIBS jointd_app)
jointd_add_test(daemon_cli_test SOURCES daemon_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(daemon_cli_test PRIVATE
  JOINTD_BINARY="$<TARGET_FILE:jointd>"
  JOINTD_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/loader/test_plugins")
add_dependencies(daemon_cli_test jointd jointd_fam jointd_pi jointd_test_plugin_wrong_abi)
if(TARGET jointd_allocation_counter)
  jointd_add_test(loop_allocation_test SOURCES loop_allocation_test.cpp
                  LIBS jointd_app jointd_backends jointd_allocation_counter)
  add_dependencies(loop_allocation_test jointd_fam jointd_pi)
endif()
jointd_add_test(supervisor_test SOURCES supervisor_test.cpp LIBS jointd_loop)
jointd_add_test(balance_guard_test SOURCES balance_guard_test.cpp LIBS jointd_loop)
jointd_add_test(control_loop_test SOURCES control_loop_test.cpp
                LIBS jointd_app jointd_backends)
add_dependencies(control_loop_test jointd_fam jointd_pi)
jointd_add_test(telemetry_csv_test SOURCES telemetry_csv_test.cpp LIBS jointd_app)
jointd_add_test(motion_start_test SOURCES motion_start_test.cpp LIBS jointd_app jointd_hal_mock)
add_dependencies(motion_start_test jointd_fam jointd_pi)
jointd_add_test(sim_crouch_test SOURCES sim_crouch_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(sim_crouch_test PRIVATE JOINTD_BINARY="$<TARGET_FILE:jointd>")
add_dependencies(sim_crouch_test jointd jointd_fam jointd_pi)

# The ILC plugin with its learning-gain limit lifted to 10 (it is 1), built as jointd_ilc.so in a
# folder of its own and never installed: supervisor_robot_test injects through it a divergence
# that no configuration of the real plugin can, searching that folder first (--plugin-dir).
add_library(jointd_ilc_unlimited MODULE ${PROJECT_SOURCE_DIR}/plugins/ilc/ilc_controller.cpp)
target_link_libraries(jointd_ilc_unlimited PRIVATE jointd_controller_abi jointd_ilc_core)
target_compile_definitions(jointd_ilc_unlimited PRIVATE JOINTD_ILC_TEST_LEARNING_GAIN_LIMIT=10.0)
set_target_properties(jointd_ilc_unlimited PROPERTIES
  PREFIX ""
  OUTPUT_NAME jointd_ilc
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_CURRENT_BINARY_DIR}/unlimited-plugins)

jointd_add_test(supervisor_robot_test SOURCES supervisor_robot_test.cpp
                LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(supervisor_robot_test PRIVATE
  JOINTD_BINARY="$<TARGET_FILE:jointd>"
  JOINTD_UNLIMITED_PLUGIN_DIR="${CMAKE_CURRENT_BINARY_DIR}/unlimited-plugins")
add_dependencies(supervisor_robot_test jointd jointd_ilc jointd_ilc_unlimited jointd_pi)

# docs/configuration.md holds what `jointd --describe-config` prints from the declarations
# (rewrite it with `cmake --build build/release --target config-reference`).
add_test(NAME config_reference_docs
         COMMAND ${CMAKE_COMMAND} -DJOINTD=$<TARGET_FILE:jointd>
                 -DDOC=${PROJECT_SOURCE_DIR}/docs/configuration.md -DMODE=check
                 -P ${PROJECT_SOURCE_DIR}/scripts/config_reference.cmake)

# ... and its plugin parameter tables what `jointd --plugin-reference` prints from the plugins'
# declarations (rewrite them with `cmake --build build/release --target plugin-reference`).
add_test(NAME plugin_reference_docs
         COMMAND ${CMAKE_COMMAND} ${JOINTD_PLUGIN_REFERENCE_ARGS} -DMODE=check
                 -P ${PROJECT_SOURCE_DIR}/scripts/config_reference.cmake)

jointd_add_test(learned_tables_test SOURCES learned_tables_test.cpp LIBS jointd_local_daemon)
target_compile_definitions(learned_tables_test PRIVATE JOINTD_BINARY="$<TARGET_FILE:jointd>")
add_dependencies(learned_tables_test jointd jointd_fam jointd_pi)

# systemd's watchdog against a stalled state directory and a frozen loop, made so by an
# LD_PRELOAD shim (slow_io_shim.cpp) that a test signals with files.
add_library(jointd_slow_io_shim SHARED slow_io_shim.cpp)
target_link_libraries(jointd_slow_io_shim PRIVATE ${CMAKE_DL_LIBS})
jointd_add_test(watchdog_test SOURCES watchdog_test.cpp)
target_compile_definitions(watchdog_test PRIVATE
  JOINTD_BINARY="$<TARGET_FILE:jointd>"
  JOINTD_SLOW_IO_SHIM="$<TARGET_FILE:jointd_slow_io_shim>")
add_dependencies(watchdog_test jointd jointd_fam jointd_pi jointd_slow_io_shim)
jointd_add_test(fatal_signals_test SOURCES fatal_signals_test.cpp
                LIBS jointd_app jointd_socketcan jointd_hal_mock)
jointd_add_test(real_time_policy_test SOURCES real_time_policy_test.cpp LIBS jointd_app)
jointd_add_test(journal_sink_test SOURCES journal_sink_test.cpp LIBS jointd_app)
jointd_add_test(balance_physics_test SOURCES balance_physics_test.cpp
                LIBS jointd_app jointd_backends jointd_kinematics urdfdom::urdfdom_model)
add_dependencies(balance_physics_test jointd_fam jointd_pi)
jointd_add_test(motion_file_test SOURCES motion_file_test.cpp LIBS jointd_config jointd_hal_joint_map)
jointd_add_test(gait_file_test SOURCES gait_file_test.cpp
                LIBS jointd_config jointd_hal_joint_map jointd_kinematics)
jointd_add_test(gait_walk_test SOURCES gait_walk_test.cpp
                LIBS jointd_app jointd_backends jointd_hal_joint_map)
add_dependencies(gait_walk_test jointd_pi)
jointd_add_test(motion_tables_sim_test SOURCES motion_tables_sim_test.cpp
                LIBS jointd_app jointd_backends)
add_dependencies(motion_tables_sim_test jointd_fam jointd_pi)
jointd_add_test(stage_timing_test SOURCES stage_timing_test.cpp LIBS jointd_app jointd_backends)
add_dependencies(stage_timing_test jointd_fam jointd_pi)
