// Learned tables per motion on the Simbody GuRoo in lockstep (config/experiments/crouch-fam.yaml,
// whose library holds the crouch and the walk): crouch → walk → crouch keeps both tables — the
// second crouch starts at the error the first one had learned, far below its first, unlearned
// cycle (FAM-off's) — and the command q_des + c never steps at a switch.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "app/daemon_app.hpp"
#include "backends.hpp"

namespace jointd {
namespace {

struct Cycle {
  std::size_t motion = 0;
  core::CycleRecord record;
};

TEST(MotionTablesSim, CrouchWalkCrouchKeepsBothTablesAndNeverStepsTheCommand) {
  app::RunOptions options;
  options.config = std::filesystem::path(JOINTD_SOURCE_DIR) / "config/experiments/crouch-fam.yaml";
  options.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
  app::Assembly assembly = app::assemble(options, app::backend_registry());
  std::string why;
  ASSERT_TRUE(jointd::hal::arm_now(*assembly.backend, why)) << why;
  core::ControlLoop::Options loop_options;
  loop_options.supervisor = assembly.supervisor;
  core::ControlLoop loop(*assembly.backend, std::move(assembly.stacks),
                         std::move(assembly.trajectory), loop_options);
  loop.prepare();
  const std::vector<std::string>& names = loop.trajectory().names();
  const auto index = [&names](const char* name) {
    return static_cast<std::size_t>(std::find(names.begin(), names.end(), name) - names.begin());
  };
  const std::size_t crouch = index("crouch");
  const std::size_t walk = index("walk");
  ASSERT_EQ(loop.current_motion(), crouch);
  std::size_t knee = 0;
  while (loop.joints()[knee].info.name != "l_knee_pitch") ++knee;

  std::vector<Cycle> cycles;
  std::vector<double> command;  // the knee's q_des + c, per trajectory tick
  std::vector<std::size_t> motion_of_tick;
  // Runs until `count` cycles of the current motion have ended; the switch asked for at the
  // start of the last one.
  const auto run_cycles = [&](std::size_t count, std::size_t next) {
    std::size_t ended = 0;
    while (ended < count) {
      const std::size_t motion = loop.current_motion();
      if (ended + 1 == count && next != motion) loop.request_motion_start(next);
      loop.tick();
      loop.cycles().drain([&](const core::CycleRecord& r) {
        cycles.push_back({motion, r});
        ++ended;
      });
      loop.telemetry().drain([&](const core::TelemetryRow& row) {
        command.push_back(row.joints[knee].desired + row.joints[knee].correction);
        motion_of_tick.push_back(loop.current_motion());
      });
    }
  };
  run_cycles(6, walk);    // 2 s settle, 6 crouch cycles of 8 s: FAM learns the crouch
  run_cycles(3, crouch);  // 3 walk cycles of 6 s: FAM learns the walk in its own table
  run_cycles(2, crouch);  // the crouch again

  std::vector<double> crouch_rms;
  for (const Cycle& c : cycles) {
    if (c.motion == crouch) crouch_rms.push_back(c.record.rms[knee]);
  }
  ASSERT_EQ(crouch_rms.size(), 8u);
  const double unlearned = crouch_rms[0];  // cycle 0, an empty table: FAM off's error
  const double learned = crouch_rms[5];    // the last crouch cycle before the walk
  const double back = crouch_rms[6];       // the first crouch cycle after it
  EXPECT_LT(learned, 0.7 * unlearned) << "FAM learned the crouch";
  EXPECT_LT(back, learned * 1.25) << "unlearned " << unlearned << ", learned " << learned;
  EXPECT_LT(back, 0.7 * unlearned) << "learned " << learned << ", back " << back;

  // No step at either switch: the largest change of the command from one trajectory tick to the
  // next around a switch is no larger than in the steady cycles of the motions themselves.
  double steady = 0;
  double at_switch = 0;
  for (std::size_t i = 1; i < command.size(); ++i) {
    const double change = std::abs(command[i] - command[i - 1]);
    bool near_switch = false;
    for (std::size_t k = i > 50 ? i - 50 : 1; k < std::min(command.size(), i + 50); ++k) {
      near_switch = near_switch || motion_of_tick[k] != motion_of_tick[k - 1];
    }
    (near_switch ? at_switch : steady) = std::max(near_switch ? at_switch : steady, change);
  }
  EXPECT_GT(steady, 0.0);
  EXPECT_LE(at_switch, 1.5 * steady) << "steady " << steady << " rad, at a switch " << at_switch;
  std::printf(
      "knee RMS (rad): crouch cycle 0 %.5f, last before walk %.5f, first after %.5f; "
      "command change per tick (rad): steady %.5f, at a switch %.5f\n",
      unlearned, learned, back, steady, at_switch);
  loop.shut_down();
}

}  // namespace
}  // namespace jointd
