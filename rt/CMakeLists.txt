# Real-time building blocks shared by the HAL and the daemon: lock-free hand-offs and duration
# histograms (header-only), the loop clocks, RT thread set-up and the unit's system-call filter's
# errno. Knows nothing else of jointd.
add_library(jointd_rt STATIC loop_clock.cpp rt_thread.cpp syscall_filter.cpp)
target_include_directories(jointd_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(jointd_rt PUBLIC jointd_settings_fields Threads::Threads)
