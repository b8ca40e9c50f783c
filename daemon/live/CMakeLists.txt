# The live view: Foxglove's WebSocket server on a thread of its own, the channels it advertises
# (the one list) with the recorder that writes them to MCAP, and the spdlog sink that publishes
# log lines.
find_package(Boost 1.74 REQUIRED CONFIG)  # asio and beast, header-only
add_library(jointd_live STATIC balance_scene.cpp channels.cpp foxglove_server.cpp log_sink.cpp
                               recorder.cpp)
target_include_directories(jointd_live PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(jointd_live
  PUBLIC jointd_live_mcap jointd_loop jointd_kinematics jointd_settings_fields nlohmann_json::nlohmann_json
         spdlog::spdlog
  PRIVATE Boost::headers fmt::fmt Threads::Threads)

# The MCAP writer (the recorder's file format), on its own: the standard library and fmt.
add_library(jointd_live_mcap STATIC mcap_writer.cpp)
target_include_directories(jointd_live_mcap PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(jointd_live_mcap PRIVATE fmt::fmt)
