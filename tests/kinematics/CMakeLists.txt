jointd_add_test(kinematics_test
  SOURCES robot_model_test.cpp
  LIBS jointd_kinematics jointd_hal_joint_map urdfdom::urdfdom_model)

# The counting allocator replaces operator new, which the sanitizers own: release builds only.
if(TARGET jointd_allocation_counter)
  jointd_add_test(kinematics_allocation_test
    SOURCES allocation_test.cpp
    LIBS jointd_kinematics jointd_allocation_counter)
endif()
