# jointd-tune: the script on PATH, its package where the script looks for it (../share/jointd/python).
install(PROGRAMS jointd-tune DESTINATION ${CMAKE_INSTALL_BINDIR})
install(DIRECTORY jointd_tune DESTINATION ${CMAKE_INSTALL_DATADIR}/jointd/python
        PATTERN "__pycache__" EXCLUDE)
