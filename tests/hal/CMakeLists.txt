jointd_add_test(hal_test
  SOURCES config_reader_test.cpp joint_map_test.cpp mock_backend_test.cpp
  LIBS jointd_hal)
