jointd_add_test(settings_test SOURCES config_reader_test.cpp config_document_test.cpp
                LIBS jointd_settings)
