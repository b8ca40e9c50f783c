# The live view against Foxglove's own client (Node, @foxglove/ws-protocol and ws, installed into
# node_modules here by scripts/install-node-deps.sh, which scripts/test.sh runs before ctest).
find_program(NODE_EXECUTABLE node REQUIRED)
add_test(NAME live_view_foxglove_client
         COMMAND ${NODE_EXECUTABLE} ${CMAKE_CURRENT_SOURCE_DIR}/live_view_test.mjs
                 $<TARGET_FILE:jointd> ${PROJECT_SOURCE_DIR}/tests/daemon/configs/mock_crouch.yaml
                 ${CMAKE_CURRENT_BINARY_DIR}/run ${PROJECT_SOURCE_DIR}/config/guroo.urdf)
set_tests_properties(live_view_foxglove_client PROPERTIES TIMEOUT 180)

# The RT thread with Foxglove's own client attached to a whole daemon, under the counting allocator.
if(TARGET jointd_allocation_counter)
  jointd_add_test(live_allocation_test SOURCES live_allocation_test.cpp
                  LIBS jointd_app jointd_hal_mock jointd_allocation_counter
                       nlohmann_json::nlohmann_json)
  target_compile_definitions(live_allocation_test PRIVATE
    JOINTD_NODE="${NODE_EXECUTABLE}"
    JOINTD_SUBSCRIBE_ALL="${CMAKE_CURRENT_SOURCE_DIR}/subscribe_all.mjs")
  add_dependencies(live_allocation_test jointd_fam jointd_pi)
endif()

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
                 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/recorded -DREFUSAL=ON
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/jointd_record_read_by_mcap_core.cmake)
set_tests_properties(live_record_read_by_mcap_core PROPERTIES TIMEOUT 180)

# The simulated GuRoo's crouch recorded with its URDF: its links follow the measured angles, its
# pelvis the simulator's base, and the messages are Foxglove's FrameTransforms and Log.
add_test(NAME live_sim_transforms_read_by_mcap_core
         COMMAND ${CMAKE_COMMAND} -DJOINTD=$<TARGET_FILE:jointd>
                 -DCONFIG=${CMAKE_CURRENT_SOURCE_DIR}/configs/sim_crouch_urdf.yaml -DDURATION=11
                 -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/mcap-reader/check_sim_transforms.js
                 -DCHECK_ARGS=8 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sim_transforms
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/jointd_record_read_by_mcap_core.cmake)
set_tests_properties(live_sim_transforms_read_by_mcap_core PROPERTIES TIMEOUT 300
                     FIXTURES_SETUP sim_recording)

# The simulated GuRoo's walk recorded with its URDF: the balance scene (the soles, the support
# polygon, the measured and planned ZMP) is Foxglove's SceneUpdate, where the transforms and the
# load cells put it, and the cycles carry the steps and distance the report has.
add_test(NAME live_sim_balance_read_by_mcap_core
         COMMAND ${CMAKE_COMMAND} -DJOINTD=$<TARGET_FILE:jointd>
                 -DCONFIG=${CMAKE_CURRENT_SOURCE_DIR}/configs/sim_gait_urdf.yaml -DDURATION=9
                 -DCHECK=${CMAKE_CURRENT_SOURCE_DIR}/mcap-reader/check_sim_balance.js
                 -DCHECK_ARGS=20 -DOUT=${CMAKE_CURRENT_BINARY_DIR}/sim_balance
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/jointd_record_read_by_mcap_core.cmake)
set_tests_properties(live_sim_balance_read_by_mcap_core PROPERTIES TIMEOUT 300)

# The committed Foxglove layout names only what that recording (the advertised channels) has.
add_test(NAME live_foxglove_layout
         COMMAND ${NODE_EXECUTABLE}
                 ${CMAKE_CURRENT_SOURCE_DIR}/mcap-reader/check_foxglove_layout.js
                 ${PROJECT_SOURCE_DIR}/docs/foxglove-layout.json
                 ${CMAKE_CURRENT_BINARY_DIR}/sim_transforms.mcap)
set_tests_properties(live_foxglove_layout PROPERTIES FIXTURES_REQUIRED sim_recording)
