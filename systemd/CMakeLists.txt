# The service unit, with the install paths filled in.
set(JOINTD_DOC_DIR ${CMAKE_INSTALL_FULL_DOCDIR})
configure_file(jointd.service.in ${CMAKE_CURRENT_BINARY_DIR}/jointd.service @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/jointd.service DESTINATION lib/systemd/system)
install(FILES jointd.sysusers DESTINATION lib/sysusers.d RENAME jointd.conf)
