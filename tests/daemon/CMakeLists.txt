jointd_add_test(config_document_test SOURCES config_document_test.cpp LIBS jointd_core)
jointd_add_test(motion_test SOURCES motion_test.cpp LIBS jointd_core)
jointd_add_test(daemon_cli_test SOURCES daemon_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(daemon_cli_test PRIVATE
  JOINTD_BINARY="$<TARGET_FILE:jointd>"
  JOINTD_TEST_PLUGIN_DIR="${CMAKE_BINARY_DIR}/tests/loader/test_plugins")
add_dependencies(daemon_cli_test jointd jointd_fam jointd_pi jointd_test_plugin_wrong_abi)
if(TARGET jointd_allocation_counter)
  jointd_add_test(loop_allocation_test SOURCES loop_allocation_test.cpp
                  LIBS jointd_core jointd_backends jointd_allocation_counter)
  add_dependencies(loop_allocation_test jointd_fam jointd_pi)
endif()
jointd_add_test(supervisor_test SOURCES supervisor_test.cpp LIBS jointd_core)
jointd_add_test(sim_crouch_test SOURCES sim_crouch_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(sim_crouch_test PRIVATE JOINTD_BINARY="$<TARGET_FILE:jointd>")
add_dependencies(sim_crouch_test jointd jointd_fam jointd_pi)
