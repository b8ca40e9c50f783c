jointd_add_test(fam_math_test SOURCES fam_math_test.cpp LIBS jointd_fam_core)
jointd_add_test(fam_plant_test SOURCES fam_plant_test.cpp LIBS jointd_fam_core)
