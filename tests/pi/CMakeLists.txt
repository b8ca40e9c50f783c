set(pi_test_sources pi_loop_test.cpp)
set(pi_test_libs jointd_pi_core)
# The counting allocator exists only without sanitizers (they own operator new).
if(TARGET jointd_allocation_counter)
  list(APPEND pi_test_sources pi_allocation_test.cpp)
  list(APPEND pi_test_libs jointd_allocation_counter)
endif()
jointd_add_test(jointd_pi_test SOURCES ${pi_test_sources} LIBS ${pi_test_libs})
