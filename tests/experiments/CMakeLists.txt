jointd_add_test(experiments_test SOURCES experiments_test.cpp LIBS nlohmann_json::nlohmann_json)
target_compile_definitions(experiments_test PRIVATE JOINTD_BINARY="$<TARGET_FILE:jointd>")
add_dependencies(experiments_test jointd jointd_fam jointd_ilc jointd_pi)
