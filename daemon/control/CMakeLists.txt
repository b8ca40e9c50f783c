# The runtime control socket: the JSON-RPC 2.0 protocol and dispatcher (pure, fuzzed), and the
# Boost.Asio Unix-socket server. The methods over the control loop (daemon_service.cpp) are part of
# jointd_core, which uses both.
add_library(jointd_control_protocol STATIC json_rpc.cpp dispatcher.cpp)
target_include_directories(jointd_control_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(jointd_control_protocol PUBLIC nlohmann_json::nlohmann_json jointd_settings_fields
                                               PRIVATE fmt::fmt spdlog::spdlog)

find_package(Boost 1.74 REQUIRED CONFIG)  # asio, header-only
add_library(jointd_control_server STATIC server.cpp)
target_link_libraries(jointd_control_server
  PUBLIC jointd_control_protocol
  PRIVATE jointd_rt Boost::headers fmt::fmt spdlog::spdlog Threads::Threads)
