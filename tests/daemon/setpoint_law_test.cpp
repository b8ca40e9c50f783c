// The set-point law: q_cmd is the corrected desired position inside the joint's range, and v_sp
// adds the position error through the gain to the desired velocity.
#include <gtest/gtest.h>

#include "core/setpoint_law.hpp"

namespace jointd::core {
namespace {

TEST(SetpointLaw, CommandClampedToTheRangeAndVelocityFromThePositionError) {
  hal::JointInfo knee;
  knee.position_min = -0.2;
  knee.position_max = 1.5;
  EXPECT_DOUBLE_EQ(commanded_position(1.0, 0.25, knee), 1.25);
  EXPECT_EQ(commanded_position(1.4, 0.25, knee), 1.5);
  EXPECT_EQ(commanded_position(0.0, -0.5, knee), -0.2);
  EXPECT_DOUBLE_EQ(velocity_setpoint(0.5, 10, 1.25, 1.0), 3.0);
  EXPECT_DOUBLE_EQ(velocity_setpoint(0.5, 10, 1.0, 1.25), -2.0);
}

}  // namespace
}  // namespace jointd::core
