# The control socket: its JSON-RPC layer, its methods in-process on the mock backend, and a
# running jointd driven over the socket and through jointctl.
jointd_add_test(json_rpc_test SOURCES json_rpc_test.cpp
                LIBS jointd_control_server spdlog::spdlog fmt::fmt)
jointd_add_test(joint_selector_test SOURCES joint_selector_test.cpp LIBS jointd_service)

add_library(jointd_local_daemon STATIC local_daemon.cpp)
target_include_directories(jointd_local_daemon PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jointd_local_daemon PUBLIC jointd_app jointd_hal_mock jointd_persist)

# The methods in-process (control_service_fixture.hpp): by concern, one binary each.
foreach(test control_service_test control_service_params_test control_service_tables_test)
  jointd_add_test(${test} SOURCES ${test}.cpp LIBS jointd_local_daemon spdlog::spdlog fmt::fmt)
  add_dependencies(${test} jointd_fam jointd_ilc jointd_pi)
endforeach()

jointd_add_test(foxglove_parameters_test SOURCES foxglove_parameters_test.cpp
                LIBS jointd_local_daemon spdlog::spdlog fmt::fmt)
add_dependencies(foxglove_parameters_test jointd_fam jointd_pi)

jointd_add_test(setpoint_stream_test SOURCES setpoint_stream_test.cpp
                LIBS jointd_local_daemon spdlog::spdlog fmt::fmt)
add_dependencies(setpoint_stream_test jointd_fam jointd_pi)

jointd_add_test(stream_client_test SOURCES stream_client_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(stream_client_test PRIVATE JOINTD_BINARY="$<TARGET_FILE:jointd>")
add_dependencies(stream_client_test jointd jointd_fam jointd_pi)

# A running jointd from the outside (control_socket_support.hpp): by concern, one binary each.
foreach(test control_socket_test control_socket_access_test control_socket_restart_test
        control_socket_jointctl_test)
  jointd_add_test(${test} SOURCES ${test}.cpp
                  LIBS jointd_control_client jointd_persist jointd_controller_abi fmt::fmt)
  target_compile_definitions(${test} PRIVATE
    JOINTD_BINARY="$<TARGET_FILE:jointd>"
    JOINTCTL_BINARY="$<TARGET_FILE:jointctl>"
    JOINTD_SLOW_PLUGIN_DIR="${JOINTD_SLOW_PLUGIN_DIR}")
  add_dependencies(${test} jointd jointctl jointd_fam jointd_pi jointd_slow_controller)
endforeach()
