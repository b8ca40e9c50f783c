# Not a ctest test: scripts/vcan-test.sh runs it inside a qemu guest with vcan0, where raw CAN
# sockets exist (this machine's kernel has no AF_CAN).
add_executable(vcan_test vcan_test.cpp)
target_link_libraries(vcan_test PRIVATE jointd_board_process_tests jointd_socketcan
                                        GTest::gtest GTest::gtest_main)
add_dependencies(vcan_test can_board_sim)

# The host-side judge of the guest's fault scenarios, on made-up candump logs.
add_test(NAME vcan_judge_test COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/judge_test.py)
