# jointctl, the operator's CLI over the control socket, and its client library (tests use it too).
add_library(jointd_control_client STATIC client.cpp)
target_include_directories(jointd_control_client PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(jointd_control_client PUBLIC nlohmann_json::nlohmann_json)

add_executable(jointctl jointctl_main.cpp command_words.cpp cycle_view.cpp setpoints.cpp)
target_link_libraries(jointctl PRIVATE jointd_control_client jointd_settings_fields CLI11::CLI11 fmt::fmt)
install(TARGETS jointctl RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
