# The HAL's interface (backend.hpp) and the registry of backends by name.
add_library(jointd_hal STATIC arming.cpp registry.cpp)
target_include_directories(jointd_hal PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(jointd_hal PUBLIC jointd_settings)

# The `joints`/`boards` section every backend's config shares.
add_library(jointd_hal_joint_map STATIC joint_map.cpp)
target_link_libraries(jointd_hal_joint_map PUBLIC jointd_hal)

# First-order joints without hardware or physics, for tests.
add_library(jointd_hal_mock STATIC mock_backend.cpp)
target_link_libraries(jointd_hal_mock PUBLIC jointd_hal PRIVATE jointd_hal_joint_map)

add_subdirectory(can)
add_subdirectory(socketcan)
add_subdirectory(can_board_sim)
