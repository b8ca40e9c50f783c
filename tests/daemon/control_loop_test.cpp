// The control loop on the mock backend, driven tick by tick: learning is paused for exactly the
// first cycle of a motion — at the start and again when the trajectory starts anew after a stop —
// and each cycle's record says so; a joint back from a fault blends into its motion instead of
// getting the error it gathered meanwhile at once; a stop ramps the motors' commands to zero and
// leaves the servo's alone.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <vector>

#include "app/daemon_app.hpp"
#include "backends.hpp"

namespace jointd {
namespace {

constexpr std::size_t kKnee = 0;  // the one joint with a learning stage (FAM) in mock_crouch.yaml
constexpr std::size_t kHip = 1;
constexpr std::size_t kElbow = 2;    // the servo
constexpr int kTicksPerCycle = 500;  // 2 s cycles at 250 Hz

// The mock backend with a board fault on demand: while `failing`, the knee's samples are invalid
// and its commands do not reach the motor. Records the last commands.
class FaultyBackend final : public hal::Backend {
 public:
  explicit FaultyBackend(hal::Backend& inner) : inner_(inner) {}
  void configure(const settings::ConfigSource& config) override { inner_.configure(config); }
  std::span<const hal::JointInfo> joints() const override { return inner_.joints(); }
  std::size_t board_count() const override { return inner_.board_count(); }
  hal::ClockKind clock() const override { return inner_.clock(); }
  double period() const override { return inner_.period(); }
  bool arm(std::string& why_not) override { return inner_.arm(why_not); }
  void disarm() override { inner_.disarm(); }
  void read(hal::StateFrame& out) noexcept override {
    inner_.read(out);
    if (failing) out.joints[kKnee].valid = false;
  }
  void write(const hal::CommandFrame& commands) noexcept override {
    sent.assign(commands.commands.begin(), commands.commands.end());
    commands_ = sent;
    if (failing) commands_[kKnee] = 0;  // the silent board drives nothing
    knee_command = commands_[kKnee];
    inner_.write(hal::CommandFrame{commands_});
  }
  void advance() noexcept override { inner_.advance(); }
  void request_arm() noexcept override { inner_.request_arm(); }
  void request_disarm() noexcept override { inner_.request_disarm(); }
  hal::Drives drives() const noexcept override { return inner_.drives(); }

  bool failing = false;
  double knee_command = 0;
  std::vector<double> sent;  // the loop's last commands

 private:
  hal::Backend& inner_;
  std::vector<double> commands_;
};

// The mock crouch of tests/daemon/configs/mock_crouch.yaml in a loop driven tick by tick.
class LoopRig {
 public:
  explicit LoopRig(const core::ControlLoop::Options& options = {})
      : assembly_(app::assemble(run_options(), app::backend_registry())),
        backend(*assembly_.backend),
        loop(backend, std::move(assembly_.stacks), std::move(assembly_.trajectory), options) {
    std::string why;
    EXPECT_TRUE(backend.arm(why)) << why;
    loop.prepare();
  }
  ~LoopRig() { loop.shut_down(); }
  LoopRig(const LoopRig&) = delete;
  LoopRig& operator=(const LoopRig&) = delete;

  void run(int ticks) {
    for (int t = 0; t < ticks; ++t) loop.tick();
  }
  // The largest |knee command| over the next `ticks` ticks.
  double run_and_watch_knee(int ticks) {
    double largest = 0;
    for (int t = 0; t < ticks; ++t) {
      loop.tick();
      largest = std::max(largest, std::abs(backend.knee_command));
    }
    return largest;
  }
  // Whether the knee's learning was frozen in each cycle recorded since the last call.
  std::vector<bool> knee_frozen_per_cycle() {
    std::vector<bool> frozen;
    loop.cycles().drain([&](const core::CycleRecord& record) {
      frozen.push_back(((record.learning_frozen >> kKnee) & 1u) != 0);
    });
    return frozen;
  }
  // The knee's |desired - measured| in the newest telemetry row (rad).
  double knee_error_now() {
    double error = 0;
    loop.telemetry().drain([&](const core::TelemetryRow& row) {
      error = std::abs(row.joints[kKnee].desired - row.joints[kKnee].measured);
    });
    return error;
  }

 private:
  static app::RunOptions run_options() {
    app::RunOptions o;
    o.config = std::filesystem::path(JOINTD_SOURCE_DIR) / "tests/daemon/configs/mock_crouch.yaml";
    o.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
    return o;
  }
  app::Assembly assembly_;

 public:
  FaultyBackend backend;
  core::ControlLoop loop;
};

TEST(ControlLoop, LearningPausesForTheFirstCycleOfEachMotionStart) {
  LoopRig rig;
  rig.run(125 + 4 * kTicksPerCycle + 10);  // the 0.5 s settle, then four cycles
  EXPECT_EQ(rig.knee_frozen_per_cycle(), (std::vector<bool>{true, false, false, false}));

  rig.loop.request_motion(false);  // finish the cycle, then hold the rest posture
  rig.run(2 * kTicksPerCycle);
  EXPECT_FALSE(rig.loop.motion_running());
  EXPECT_EQ(rig.knee_frozen_per_cycle(), (std::vector<bool>{false})) << "the cycle it finished";

  rig.loop.request_motion(true);  // the trajectory starts anew
  rig.run(3 * kTicksPerCycle + 10);
  EXPECT_TRUE(rig.loop.motion_running());
  EXPECT_EQ(rig.knee_frozen_per_cycle(), (std::vector<bool>{true, false, false}));
  EXPECT_EQ(rig.loop.supervisor().counters().guard_trips, 0u);
}

struct Recovery {
  double first_command = 0;  // V, the largest knee command in the first 0.1 s back
  double error_after = 0;    // rad, the knee's tracking error 1 s after it came back
  std::vector<bool> frozen;  // per cycle
};

// The knee's board falls silent for 0.2 s in the second cycle, around the bottom of the crouch,
// while the motion moves on (unless `fault` is false); then the run goes on to the end of the
// fourth cycle.
Recovery recover(double blend_s, bool fault = true) {
  core::ControlLoop::Options options;
  options.recovery_blend_s = blend_s;
  LoopRig rig(options);
  rig.run(125 + kTicksPerCycle + 200);  // phase 0.4 of cycle 1
  rig.backend.failing = fault;
  rig.run(50);
  rig.backend.failing = false;
  Recovery r;
  r.first_command = rig.run_and_watch_knee(25);
  rig.run(225);
  r.error_after = rig.knee_error_now();
  rig.run(125 + 4 * kTicksPerCycle + 10 - (125 + kTicksPerCycle + 500));
  r.frozen = rig.knee_frozen_per_cycle();
  EXPECT_EQ(rig.loop.supervisor().counters().guard_trips, 0u);
  return r;
}

TEST(ControlLoop, AJointBackFromAFaultBlendsIntoItsMotion) {
  const Recovery at_once = recover(0);
  const Recovery blended = recover(0.5);
  const Recovery no_fault = recover(0.5, false);
  // Measured: 16.6 V at once, 8.1 V blended, 3.3 V at the same moment without a fault.
  EXPECT_LT(blended.first_command, 0.6 * at_once.first_command)
      << "V: without the blend the gathered error asks for a jump";
  EXPECT_LT(blended.error_after, 1.2 * no_fault.error_after)
      << "rad: back on its trajectory once the blend is done";
  EXPECT_EQ(blended.frozen, (std::vector<bool>{true, true, false, false}))
      << "the cycle of the fault and the blend is not learned from";
}

TEST(ControlLoop, AStopRampsTheMotorsToZeroAndLeavesTheServoAlone) {
  LoopRig stopped;
  LoopRig running;
  EXPECT_DOUBLE_EQ(stopped.loop.trajectory_period(), 0.02) << "4 ms times the divider of 5";
  const int before = 125 + kTicksPerCycle / 4;  // a quarter into the first cycle
  stopped.run(before);
  running.run(before);
  stopped.loop.request_stop();
  const std::size_t ramp_ticks = 50;  // the default 0.2 s at 4 ms
  for (std::size_t t = 0; t <= ramp_ticks; ++t) {
    ASSERT_FALSE(stopped.loop.finished()) << t;
    stopped.loop.tick();
    running.loop.tick();
    const double scale = static_cast<double>(ramp_ticks - t) / ramp_ticks;
    for (const std::size_t motor : {kKnee, kHip}) {
      EXPECT_LE(std::abs(stopped.backend.sent[motor]), 24 * scale + 1e-12) << t;
    }
    EXPECT_EQ(stopped.backend.sent[kElbow], running.backend.sent[kElbow]) << "servo, tick " << t;
  }
  EXPECT_TRUE(stopped.loop.finished()) << "on the tick that sent the zero command";
  EXPECT_EQ(stopped.backend.sent[kKnee], 0.0);
  EXPECT_EQ(stopped.backend.sent[kHip], 0.0);
  EXPECT_NE(stopped.backend.sent[kElbow], 0.0);
}

}  // namespace
}  // namespace jointd
