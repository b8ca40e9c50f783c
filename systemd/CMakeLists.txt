# The service unit and its generator, with the install paths filled in.
set(JOINTD_DOC_DIR ${CMAKE_INSTALL_FULL_DOCDIR})
set(JOINTD_CONFIG ${CMAKE_INSTALL_FULL_SYSCONFDIR}/jointd/jointd.yaml)
configure_file(jointd.service.in ${CMAKE_CURRENT_BINARY_DIR}/jointd.service @ONLY)
configure_file(jointd-generator.in ${CMAKE_CURRENT_BINARY_DIR}/jointd-generator @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/jointd.service DESTINATION lib/systemd/system)
install(PROGRAMS ${CMAKE_CURRENT_BINARY_DIR}/jointd-generator
        DESTINATION lib/systemd/system-generators)
install(FILES jointd.sysusers DESTINATION lib/sysusers.d RENAME jointd.conf)
