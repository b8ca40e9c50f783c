pkg_check_modules(FUZZYLITE REQUIRED IMPORTED_TARGET fuzzylite)
add_executable(fam_bench fam_bench.cpp)
target_link_libraries(fam_bench PRIVATE jointd_fam_core benchmark::benchmark PkgConfig::FUZZYLITE)
