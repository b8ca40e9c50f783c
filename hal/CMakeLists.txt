add_library(jointd_hal STATIC registry.cpp config_source.cpp config_reader.cpp joint_map.cpp
            mock_backend.cpp)
target_include_directories(jointd_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(jointd_hal PUBLIC yaml-cpp)

add_subdirectory(can)
add_subdirectory(socketcan)
add_subdirectory(can_board_sim)
