# The docs kept true by test: their examples run against a live jointd on the shipped config, and
# docs/control-socket.md's method table is what the dispatcher serves.

# Every `jointctl` and JSON-RPC example of docs/*.md and README.md (doc_examples.py says how they
# are found and checked).
file(GLOB jointd_docs ${PROJECT_SOURCE_DIR}/docs/*.md)
add_test(NAME doc_examples
         COMMAND python3 ${CMAKE_CURRENT_SOURCE_DIR}/doc_examples.py
                 --jointd $<TARGET_FILE:jointd> --jointctl $<TARGET_FILE:jointctl>
                 --plugin-dir ${JOINTD_PLUGIN_BUILD_DIR} --source ${PROJECT_SOURCE_DIR}
                 ${jointd_docs} ${PROJECT_SOURCE_DIR}/README.md)

# The method table: `describe_methods` prints it from the daemon's `methods`;
# `cmake --build build/release --target method-reference` rewrites it, method_reference_docs fails
# while the doc differs.
add_executable(describe_methods describe_methods.cpp)
target_link_libraries(describe_methods PRIVATE jointd_local_daemon spdlog::spdlog)
target_compile_definitions(describe_methods PRIVATE
  JOINTD_PLUGIN_BUILD_DIR="${JOINTD_PLUGIN_BUILD_DIR}"
  JOINTD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(describe_methods jointd_fam jointd_pi)
set(method_reference_args
    -DBLOCK=method-reference -DGENERATOR=$<TARGET_FILE:describe_methods>
    -DSHOWN=tests/docs/describe_methods -DDOC=${PROJECT_SOURCE_DIR}/docs/control-socket.md)
add_custom_target(method-reference
  COMMAND ${CMAKE_COMMAND} ${method_reference_args} -DMODE=update
          -P ${PROJECT_SOURCE_DIR}/scripts/config_reference.cmake
  DEPENDS describe_methods
  COMMENT "Writing the method table into docs/control-socket.md")
add_test(NAME method_reference_docs
         COMMAND ${CMAKE_COMMAND} ${method_reference_args} -DMODE=check
                 -P ${PROJECT_SOURCE_DIR}/scripts/config_reference.cmake)
