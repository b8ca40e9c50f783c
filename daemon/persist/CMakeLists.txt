# Crash-safe files for the daemon's learned tables.
add_library(jointd_persist STATIC atomic_file.cpp)
target_include_directories(jointd_persist PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
