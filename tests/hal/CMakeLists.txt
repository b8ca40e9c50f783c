jointd_add_test(hal_test
  SOURCES joint_map_test.cpp mock_backend_test.cpp
  LIBS jointd_hal_joint_map jointd_hal_mock)

# The HAL contract on every backend the daemon knows, through its registry.
jointd_add_test(hal_conformance_test
  SOURCES conformance_test.cpp
  LIBS jointd_backends jointd_hal_joint_map yaml-cpp)
