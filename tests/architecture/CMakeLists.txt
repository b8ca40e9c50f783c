# The room table of docs/architecture.md, enforced on the source tree, and shown to fail on planted
# violations.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME architecture_rooms
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_rooms.py
                 --root ${PROJECT_SOURCE_DIR})
add_test(NAME architecture_planted_violations
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/planted_violation_test.py)
# No source file over 600 lines, no function of the non-test C++ over 60 (clang-tidy over the
# units of this build's compile_commands.json that hold a long brace block, by ninja's dependency
# log); offenders that others split are listed, and the list only shrinks.
add_test(NAME source_sizes
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_sizes.py
                 --root ${PROJECT_SOURCE_DIR} --build ${PROJECT_BINARY_DIR})
# clang-tidy runs on every core: ctest holds them for it.
set_tests_properties(source_sizes PROPERTIES PROCESSORS 2 TIMEOUT 1200)
add_test(NAME source_sizes_prefilter
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_sizes_test.py)
