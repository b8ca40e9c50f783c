# The live view against Foxglove's own client (Node, @foxglove/ws-protocol and ws, installed into
# node_modules here by scripts/install-node-deps.sh, which scripts/test.sh runs before ctest).
find_program(NODE_EXECUTABLE node REQUIRED)
add_test(NAME live_view_foxglove_client
         COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/live_view_test.mjs
                 $<TARGET_FILE:jointd> ${PROJECT_SOURCE_DIR}/tests/daemon/configs/mock_crouch.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/run)
set_tests_properties(live_view_foxglove_client PROPERTIES TIMEOUT 180)
