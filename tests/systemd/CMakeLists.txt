add_test(NAME systemd_unit_verify
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/verify_unit.sh ${PROJECT_BINARY_DIR}/systemd/jointd.service
                 $<TARGET_FILE:jointd> $<TARGET_FILE:jointd-disarm>)
add_test(NAME systemd_generator
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/generator_test.sh
                 ${PROJECT_BINARY_DIR}/systemd/jointd-generator $<TARGET_FILE:jointd-disarm>
                 ${PROJECT_SOURCE_DIR}/config)
add_test(NAME systemd_disarm_cli
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/disarm_cli_test.sh $<TARGET_FILE:jointd-disarm>
                 ${PROJECT_SOURCE_DIR}/config)
add_test(NAME systemd_syscall_audit
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/syscall_audit.sh ${PROJECT_BINARY_DIR}/systemd/jointd.service
                 $<TARGET_FILE:jointd> $<TARGET_FILE:jointd-disarm> $<TARGET_FILE:jointctl>
                 ${PROJECT_BINARY_DIR}/systemd/jointd-generator ${PROJECT_SOURCE_DIR}/config)
