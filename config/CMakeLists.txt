# Robot files. The HAL section names its model relatively (hal/guroo.yaml -> ../guroo.urdf), so
# both keep their layout under the config folder.
install(FILES guroo.urdf DESTINATION ${JOINTD_CONFIG_INSTALL_DIR})
install(DIRECTORY hal/ DESTINATION ${JOINTD_CONFIG_INSTALL_DIR}/hal FILES_MATCHING PATTERN "*.yaml")
install(DIRECTORY motions/ DESTINATION ${JOINTD_CONFIG_INSTALL_DIR}/motions
        FILES_MATCHING PATTERN "*.yaml")
install(FILES jointd.yaml guroo-crouch.yaml fam-default.yaml DESTINATION ${JOINTD_CONFIG_INSTALL_DIR})
