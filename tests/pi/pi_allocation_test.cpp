// update and set_settings run on the 250 Hz thread: neither may touch the heap.
#include <gtest/gtest.h>

#include <limits>

#include "allocation_counter.hpp"
#include "pi_loop.hpp"

namespace jointd::pi {
namespace {

TEST(PiLoopAllocation, UpdateAndGainChangesAllocateNothing) {
  PiLoop loop(0.004, PiSettings{.kp = 10.0,
                                .ki = 50.0,
                                .output_limit = 24.0,
                                .anti_windup = AntiWindup::kBackCalculation,
                                .tracking_gain = 5.0});
  const test::AllocationScope scope;
  for (int i = 0; i < 1000; ++i) loop.update(0.01 * i, 0.005 * i);  // ends saturated
  loop.set_settings(PiSettings{.kp = 20.0,
                               .ki = 80.0,
                               .output_limit = 12.0,
                               .anti_windup = AntiWindup::kConditional,
                               .tracking_gain = 0.0});
  loop.update(std::numeric_limits<double>::quiet_NaN(), 0.0);
  loop.update(1.0, 0.0);
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(loop.non_finite_inputs(), 1u);
}

}  // namespace
}  // namespace jointd::pi
