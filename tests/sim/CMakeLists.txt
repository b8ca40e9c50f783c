find_package(mujoco CONFIG REQUIRED)

jointd_add_test(sim_test
  SOURCES model_test.cpp stand_test.cpp pendulum_test.cpp delay_test.cpp payload_test.cpp
          determinism_test.cpp config_error_test.cpp
          foot_sensor_test.cpp
  LIBS jointd_sim jointd_sim_mujoco mujoco::mujoco GTest::gmock)

# The laws and the firmware on their own, through the backend's internal headers.
jointd_add_test(sim_parts_test
  SOURCES firmware_test.cpp actuator_test.cpp encoder_noise_test.cpp
  LIBS jointd_sim)
target_include_directories(sim_parts_test PRIVATE ${PROJECT_SOURCE_DIR}/sim_backend/src)

# The counting allocator replaces operator new, which the sanitizers own: release builds only.
if(TARGET jointd_allocation_counter)
  jointd_add_test(sim_allocation_test
    SOURCES allocation_test.cpp
    LIBS jointd_sim jointd_sim_mujoco jointd_allocation_counter)
endif()
