jointd_add_test(rt_test
  SOURCES triple_buffer_test.cpp seqlock_test.cpp spsc_ring_test.cpp mailbox_test.cpp
          latency_histogram_test.cpp log_histogram_test.cpp loop_clock_test.cpp
          rate_limited_counter_test.cpp
          rt_thread_test.cpp
  LIBS jointd_rt jointd_controller_abi)

# The counting allocator replaces operator new, which the sanitizers own: release builds only.
if(TARGET jointd_allocation_counter)
  jointd_add_test(rt_allocation_test
    SOURCES rt_allocation_test.cpp
    LIBS jointd_rt jointd_controller_abi jointd_allocation_counter)
endif()
