# The live view against Foxglove's own client (Node, @foxglove/ws-protocol and ws, installed into
# node_modules here by scripts/install-node-deps.sh, which scripts/test.sh runs before ctest).
find_program(NODE_EXECUTABLE node REQUIRED)
add_test(NAME live_view_foxglove_client
         COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/live_view_test.mjs
                 $<TARGET_FILE:jointd> ${PROJECT_SOURCE_DIR}/tests/daemon/configs/mock_crouch.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/run ${PROJECT_SOURCE_DIR}/config/guroo.urdf)
set_tests_properties(live_view_foxglove_client PROPERTIES TIMEOUT 180)

jointd_add_test(live_mcap_writer_test SOURCES mcap_writer_test.cpp LIBS jointd_live_mcap)

# A recording read back by the format authors' readers (npm @mcap/core, installed into
# mcap-reader/node_modules by scripts/install-node-deps.sh).
add_executable(write_sample_mcap write_sample_mcap.cpp)
target_link_libraries(write_sample_mcap PRIVATE jointd_live_mcap fmt::fmt
                                                nlohmann_json::nlohmann_json)
add_test(NAME live_mcap_read_by_mcap_core
         COMMAND ${CMAKE_COMMAND} -DWRITER=$<TARGET_FILE:write_sample_mcap>
                 -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/mcap-reader/check_recording.js
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sample
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/mcap_read_by_mcap_core.cmake)

# A real jointd's --record read back by @mcap/core and compared with the run's report.
add_test(NAME live_record_read_by_mcap_core
         COMMAND ${CMAKE_COMMAND} -DJOINTD=$<TARGET_FILE:jointd>
                 -DCONFIG=${PROJECT_SOURCE_DIR}/tests/daemon/configs/mock_crouch.yaml
                 -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/mcap-reader/check_jointd_recording.js
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/recorded
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/jointd_record_read_by_mcap_core.cmake)
set_tests_properties(live_record_read_by_mcap_core PROPERTIES TIMEOUT 180)
