# GuRoo's motor boards simulated over an inner plant backend (the firmware side of the protocol),
# the lockstep `can_sim` backend, and a board process for a real or socketpair bus.
add_library(jointd_can_board_sim STATIC board_simulator.cpp can_sim_backend.cpp board_server.cpp)
target_include_directories(jointd_can_board_sim PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(jointd_can_board_sim PUBLIC jointd_socketcan jointd_can_codec jointd_hal
                                           jointd_hal_joint_map)

add_executable(can_board_sim can_board_sim_main.cpp)
target_link_libraries(can_board_sim PRIVATE jointd_can_board_sim jointd_hal_mock)
