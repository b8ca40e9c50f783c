# The board protocol's pure codec: no I/O, so the firmware side, the daemon side and the fuzz
# target share it as it is.
add_library(jointd_can_codec STATIC codec.cpp)
target_include_directories(jointd_can_codec PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
