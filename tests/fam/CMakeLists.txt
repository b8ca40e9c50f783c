jointd_add_test(fam_math_test SOURCES fam_math_test.cpp LIBS jointd_fam_core)
jointd_add_test(fam_plant_test SOURCES fam_plant_test.cpp LIBS jointd_fam_core)
jointd_add_test(fam_table_file_test SOURCES fam_table_file_test.cpp LIBS jointd_loader jointd_persist)
add_dependencies(fam_table_file_test jointd_fam)

# The measured delay (plugins/abi delay_estimator.hpp) and both learners' `auto`, through the
# loader; the zero-allocation test needs the counting allocator (not under the sanitizers).
if(TARGET jointd_allocation_counter)
  jointd_add_test(auto_delay_test SOURCES auto_delay_test.cpp
                  LIBS jointd_loader jointd_allocation_counter)
  add_dependencies(auto_delay_test jointd_fam jointd_ilc)
endif()
