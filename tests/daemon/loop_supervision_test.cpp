// The supervisor inside the control loop, on the mock backend: learning is paused for exactly the
// first cycle of a motion — at the start and again when the trajectory starts anew after a stop —
// and each cycle's record says so.
#include <gtest/gtest.h>

#include <filesystem>
#include <vector>

#include "app/daemon_app.hpp"
#include "backends.hpp"

namespace jointd {
namespace {

constexpr std::size_t kKnee = 0;  // the one joint with a learning stage (FAM) in mock_crouch.yaml
constexpr int kTicksPerCycle = 500;  // 2 s cycles at 250 Hz

class LoopSupervision : public ::testing::Test {
 protected:
  LoopSupervision()
      : assembly_(app::assemble(options(), app::backend_registry())),
        loop_(*assembly_.backend, std::move(assembly_.stacks), std::move(assembly_.trajectory),
              core::ControlLoop::Options{}) {
    std::string why;
    EXPECT_TRUE(assembly_.backend->arm(why)) << why;
    loop_.prepare();
  }
  ~LoopSupervision() override { loop_.shut_down(); }
  static app::RunOptions options() {
    app::RunOptions o;
    o.config = std::filesystem::path(JOINTD_SOURCE_DIR) / "tests/daemon/configs/mock_crouch.yaml";
    o.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
    return o;
  }
  void run(int ticks) {
    for (int t = 0; t < ticks; ++t) loop_.tick();
  }
  // Whether the knee's learning was frozen in each cycle recorded since the last call.
  std::vector<bool> knee_frozen_per_cycle() {
    std::vector<bool> frozen;
    loop_.cycles().drain([&](const core::CycleRecord& record) {
      frozen.push_back(((record.learning_frozen >> kKnee) & 1u) != 0);
    });
    return frozen;
  }

  app::Assembly assembly_;
  core::ControlLoop loop_;
};

TEST_F(LoopSupervision, LearningPausesForTheFirstCycleOfEachMotionStart) {
  run(125 + 4 * kTicksPerCycle + 10);  // the 0.5 s settle, then four cycles
  EXPECT_EQ(knee_frozen_per_cycle(), (std::vector<bool>{true, false, false, false}));

  loop_.request_motion(false);  // finish the cycle, then hold the rest posture
  run(2 * kTicksPerCycle);
  EXPECT_FALSE(loop_.motion_running());
  EXPECT_EQ(knee_frozen_per_cycle(), (std::vector<bool>{false})) << "the cycle it finished";

  loop_.request_motion(true);  // the trajectory starts anew
  run(3 * kTicksPerCycle + 10);
  EXPECT_TRUE(loop_.motion_running());
  EXPECT_EQ(knee_frozen_per_cycle(), (std::vector<bool>{true, false, false}));
  EXPECT_EQ(loop_.supervisor().counters().guard_trips, 0u);
}

}  // namespace
}  // namespace jointd
