# The daemon side of the board protocol: the host (its pure safety state machine, settings, joint
# tracking and log text, and the I/O shell over them) over a frame transport (raw CAN
# socket or a socketpair for host tests), and the `socketcan` HAL backend.
add_library(jointd_socketcan STATIC transport.cpp host_safety.cpp host_settings.cpp host_events.cpp
                                   joint_tracker.cpp can_host.cpp disarm.cpp socketcan_backend.cpp)
target_include_directories(jointd_socketcan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(jointd_socketcan PUBLIC jointd_can_codec jointd_hal jointd_hal_joint_map jointd_rt
                                        Threads::Threads)

# The unit's ExecStopPost: the disarm frames of the daemon's config, from outside the daemon.
add_executable(jointd-disarm jointd_disarm_main.cpp)
target_link_libraries(jointd-disarm PRIVATE jointd_socketcan jointd_settings)
install(TARGETS jointd-disarm RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
