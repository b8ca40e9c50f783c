// The loaded plugins' update and set_params, called through the C ABI the way the RT thread calls
// them, touch no heap. The counting operator new of this binary also serves the dlopened plugins.
#include <gtest/gtest.h>

#include <array>
#include <filesystem>
#include <string_view>
#include <vector>

#include "allocation_counter.hpp"
#include "params.hpp"
#include "plugin_loader.hpp"

namespace jointd::loader {
namespace {

void expect_rt_calls_allocate_nothing(std::string_view name, double period_s) {
  const std::array dirs{std::filesystem::path(JOINTD_PLUGIN_BUILD_DIR)};
  const ControllerPlugin plugin = load_controller_plugin_by_name(name, dirs);
  const jointd_controller_descriptor& d = plugin.descriptor();
  const jointd_create_info info{"test_joint", period_s};
  void* self = d.create(&info);
  ASSERT_NE(self, nullptr);
  const std::vector<double> values = default_param_values(d);
  std::array<char, 256> err{};
  ASSERT_EQ(d.configure(self, values.data(), err.data(), err.size()), 0) << err.data();
  d.activate(self);

  jointd_joint_signals io{};
  io.flags = JOINTD_SIGNAL_MOTION_ACTIVE;
  io.motion_period_s = 2.0;
  std::size_t allocations = 0;
  {
    const test::AllocationScope scope;
    for (int tick = 0; tick < 500; ++tick) {
      io.phase = (tick % 100) / 100.0;
      io.position_desired = 0.01 * (tick % 37);
      io.velocity_setpoint = 0.02 * (tick % 41);
      io.velocity_measured = 0.015 * (tick % 29);
      d.update(self, &io);
      if (tick == 250) d.set_params(self, values.data());
    }
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0u) << name;
  d.deactivate(self);
  d.destroy(self);
}

TEST(PluginAllocation, PiUpdateAndSetParamsAllocateNothing) {
  expect_rt_calls_allocate_nothing("pi", 0.004);
}

#ifdef JOINTD_TEST_FAM_PLUGIN
TEST(PluginAllocation, FamUpdateAndSetParamsAllocateNothing) {
  expect_rt_calls_allocate_nothing("fam", 0.02);
}
#endif

}  // namespace
}  // namespace jointd::loader
