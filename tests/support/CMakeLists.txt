# Replaces global operator new/delete: link it only into test binaries. Under ASan the sanitizer
# owns the allocator, so the counting tests are built only without it.
if(NOT JOINTD_SANITIZE)
  add_library(jointd_allocation_counter OBJECT allocation_counter.cpp)
  target_include_directories(jointd_allocation_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
endif()
