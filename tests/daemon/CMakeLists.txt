jointd_add_test(config_document_test SOURCES config_document_test.cpp LIBS jointd_core)
jointd_add_test(motion_test SOURCES motion_test.cpp LIBS jointd_core)
