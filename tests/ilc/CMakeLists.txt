jointd_add_test(ilc_math_test SOURCES ilc_math_test.cpp LIBS jointd_ilc_core)
jointd_add_test(ilc_plant_test SOURCES ilc_plant_test.cpp LIBS jointd_ilc_core jointd_fam_core)

# The plugin through the loader, as the daemon drives it; the zero-allocation test only where the
# counting allocator exists (not under the sanitizers, which own operator new).
set(ilc_plugin_test_sources ilc_plugin_test.cpp)
set(ilc_plugin_test_libs jointd_loader)
if(TARGET jointd_allocation_counter)
  list(APPEND ilc_plugin_test_sources ilc_allocation_test.cpp)
  list(APPEND ilc_plugin_test_libs jointd_allocation_counter)
endif()
jointd_add_test(ilc_plugin_test SOURCES ${ilc_plugin_test_sources} LIBS ${ilc_plugin_test_libs})
add_dependencies(ilc_plugin_test jointd_ilc)
