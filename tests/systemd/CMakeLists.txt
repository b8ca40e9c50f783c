add_test(NAME systemd_unit_verify
         COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/verify_unit.sh ${PROJECT_BINARY_DIR}/systemd/jointd.service
                 $<TARGET_FILE:jointd>)
