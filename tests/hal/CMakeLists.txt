jointd_add_test(hal_test
  SOURCES joint_map_test.cpp mock_backend_test.cpp
  LIBS jointd_hal_joint_map jointd_hal_mock)
