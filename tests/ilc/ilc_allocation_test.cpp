// The ILC's [RT] calls touch no heap: ticks across cycle boundaries (where the whole per-cycle
// update runs), runtime parameter changes and the learner ops, through the C ABI.
#include <gtest/gtest.h>

#include <array>
#include <cstring>
#include <vector>

#include "allocation_counter.hpp"
#include "ilc_plugin_fixture.hpp"

namespace jointd::test {
namespace {

TEST(IlcAllocation, UpdateAcrossCycleBoundariesAndLearnerOpsAllocateNothing) {
  IlcInstance ilc({{"harmonics", 8}});
  ilc.run_cycles(2);
  std::vector<std::byte> blob = ilc.export_blob();
  std::vector<double> values = loader::default_param_values(IlcInstance::d());
  std::array<char, 256> err{};
  std::size_t allocations = 0;
  {
    const AllocationScope scope;
    ilc.run_cycles(3);  // three per-cycle updates
    IlcInstance::d().set_params(ilc.self(), values.data());
    ilc.run_cycles(1);
    ilc.ops().checkpoint(ilc.self());
    ilc.ops().export_state(ilc.self(), blob.data(), blob.size());
    ilc.ops().rollback(ilc.self());
    ilc.ops().import_state(ilc.self(), blob.data(), blob.size(), err.data(), err.size());
    ilc.ops().reset(ilc.self());
    allocations = scope.count();
  }
  EXPECT_EQ(allocations, 0u);
  learned::Header header;
  std::memcpy(&header, blob.data(), sizeof header);
  EXPECT_EQ(header.updates, 5u) << "one update before the scope, four inside it";
}

}  // namespace
}  // namespace jointd::test
