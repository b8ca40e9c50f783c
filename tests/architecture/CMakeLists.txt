# The room table of docs/architecture.md, enforced on the source tree, and shown to fail on planted
# violations.
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME architecture_rooms
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/check_rooms.py
                 --root ${PROJECT_SOURCE_DIR})
add_test(NAME architecture_planted_violations
         COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/planted_violation_test.py)
