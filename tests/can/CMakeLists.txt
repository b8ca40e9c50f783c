jointd_add_test(can_codec_test SOURCES codec_test.cpp LIBS jointd_can_codec jointd_hal_joint_map)
jointd_add_test(can_host_test SOURCES host_safety_test.cpp host_settings_test.cpp LIBS jointd_socketcan)
jointd_add_test(can_board_test SOURCES board_simulator_test.cpp can_sim_test.cpp
                foot_frames_test.cpp
                LIBS jointd_can_board_sim jointd_hal_mock jointd_sim)

# The socketcan backend against the board process over a socketpair. The same tests run over
# vcan0 in the qemu test (tests/vcan).
add_library(jointd_board_process_tests OBJECT board_process.cpp)
target_link_libraries(jointd_board_process_tests PUBLIC jointd_socketcan GTest::gtest)
target_include_directories(jointd_board_process_tests PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(jointd_board_process_tests PUBLIC
  JOINTD_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  JOINTD_CAN_BOARD_SIM="$<TARGET_FILE:can_board_sim>")
jointd_add_test(can_socketpair_test SOURCES socketpair_bus.cpp
                LIBS jointd_board_process_tests jointd_socketcan)
add_dependencies(can_socketpair_test can_board_sim)

jointd_add_test(can_sim_crouch_test SOURCES sim_crouch_over_can_test.cpp
                LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(can_sim_crouch_test PRIVATE JOINTD_BINARY="$<TARGET_FILE:jointd>")
add_dependencies(can_sim_crouch_test jointd jointd_pi jointd_fam)

jointd_add_test(can_disarm_test SOURCES disarm_test.cpp LIBS jointd_socketcan jointd_can_board_sim
                jointd_hal_mock)
