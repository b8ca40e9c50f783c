// The control loop on the mock backend, driven tick by tick: learning is paused for exactly the
// first cycle of a motion — at the start and again when the trajectory starts anew after a stop —
// and each cycle's record says so; a joint back from a fault blends into its motion instead of
// getting the error it gathered meanwhile at once; a stop ramps the motors' commands to zero and
// leaves the servo's alone; a run that waits for an operator drives nothing until armed, then
// holds where the joints are until the motion is started; disarming stops the motors and the
// motion; a value that is not a number anywhere in a joint's loop zeroes that joint's motor (a
// servo holds), is counted and reported once, while the other joints run on.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <span>
#include <vector>

#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>

#include "app/daemon_app.hpp"
#include "app/telemetry_csv.hpp"
#include "backends.hpp"
#include "core/setpoint_law.hpp"
#include "faulty_backend.hpp"
#include "live/channels.hpp"

namespace jointd {
namespace {

constexpr std::size_t kKnee = 0;  // the one joint with a learning stage (FAM) in mock_crouch.yaml
constexpr std::size_t kHip = 1;
constexpr std::size_t kElbow = 2;    // the servo
constexpr int kTicksPerCycle = 500;  // 2 s cycles at 250 Hz

// A stage that can be made to give NaN: as the knee's trajectory stage its correction, as the
// hip's velocity stage its motor command (otherwise half its velocity set-point, in V).
struct Poison {
  static inline bool correction = false;
  static inline bool output = false;
};

const jointd_controller_descriptor& poison_stage(jointd_rate rate) {
  static constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
  static int self = 0;
  const auto create = [](const jointd_create_info*) -> void* { return &self; };
  const auto nothing = [](void*) {};
  const auto configure = [](void*, const double*, char*, std::size_t) { return 0; };
  const auto set_params = [](void*, const double*) {};
  static const jointd_controller_descriptor trajectory{JOINTD_CONTROLLER_ABI_VERSION,
                                                       "poison",
                                                       "NaN on demand",
                                                       JOINTD_RATE_TRAJECTORY,
                                                       0,
                                                       nullptr,
                                                       create,
                                                       nothing,
                                                       configure,
                                                       nothing,
                                                       nothing,
                                                       set_params,
                                                       [](void*, jointd_joint_signals* io) {
                                                         io->position_correction =
                                                             Poison::correction ? kNaN : 0;
                                                       },
                                                       nullptr};
  static const jointd_controller_descriptor joint{
      JOINTD_CONTROLLER_ABI_VERSION,
      "poison",
      "NaN on demand",
      JOINTD_RATE_JOINT,
      0,
      nullptr,
      create,
      nothing,
      configure,
      nothing,
      nothing,
      set_params,
      [](void*, jointd_joint_signals* io) {
        io->motor_command = Poison::output ? kNaN : 0.5 * io->velocity_setpoint;
      },
      nullptr};
  return rate == JOINTD_RATE_TRAJECTORY ? trajectory : joint;
}

// The mock crouch of tests/daemon/configs/mock_crouch.yaml in a loop driven tick by tick.
class LoopRig {
 public:
  // The backend armed before the loop starts, as a run with motion.start auto does, or not.
  explicit LoopRig(const core::ControlLoop::Options& options = {}, bool armed = true,
                   std::size_t faulty = kKnee, bool poisoned = false)
      : assembly_(assembled(poisoned)),
        backend(*assembly_.backend, faulty),
        loop(backend, std::move(assembly_.stacks), std::move(assembly_.trajectory), options) {
    std::string why;
    if (armed) {
      EXPECT_TRUE(jointd::hal::arm_now(backend, why)) << why;
    }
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
      largest = std::max(largest, std::abs(backend.faulty_command));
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
  // Poisoned: the knee's FAM and the hip's PI are Poison stages.
  static app::Assembly assembled(bool poisoned) {
    app::Assembly a = app::assemble(run_options(), app::backend_registry());
    if (poisoned) {
      const double period = a.backend->period();
      auto& knee = a.stacks[kKnee].trajectory_stages;
      knee.clear();
      knee.push_back(std::make_unique<core::ControllerInstance>(
          poison_stage(JOINTD_RATE_TRAJECTORY), "knee", period * core::kTrajectoryDivider,
          std::span<const double>{}));
      a.stacks[kHip].velocity_stage = std::make_unique<core::ControllerInstance>(
          poison_stage(JOINTD_RATE_JOINT), "hip", period, std::span<const double>{});
    }
    return a;
  }
  app::Assembly assembly_;

 public:
  test::FaultyBackend backend;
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

// While the knee blends back from a fault, its q_cmd is the blend's, not q_des + c: the telemetry
// CSV and the live view's /jointd/joints both carry the loop's own, the same value.
TEST(ControlLoop, TelemetryAndTheLiveViewShowTheCommandTheLoopComputed) {
  LoopRig rig;
  rig.run(125 + kTicksPerCycle + 200);
  rig.backend.failing = true;
  rig.run(50);
  rig.backend.failing = false;
  rig.loop.telemetry().drain([](const core::TelemetryRow&) {});
  rig.run(25);  // five trajectory ticks into the 0.5 s blend

  const std::filesystem::path file = std::filesystem::temp_directory_path() /
                                     ("jointd-loop-telemetry-" + std::to_string(::getpid()));
  std::vector<double> live_view;
  std::vector<double> law_without_blend;
  {
    app::TelemetryCsv csv(file, rig.loop.joints(), {}, false);
    const std::vector<std::string> names{"knee", "hip", "elbow"};
    rig.loop.telemetry().drain([&](const core::TelemetryRow& row) {
      csv.write(row);
      const auto message = nlohmann::json::parse(live::joints_message(row, names, {}));
      live_view.push_back(message["joints"][kKnee]["commanded"].get<double>());
      const core::JointSample& knee = row.joints[kKnee];
      law_without_blend.push_back(
          core::commanded_position(knee.desired, knee.correction, rig.loop.joints()[kKnee].info));
      EXPECT_EQ(live_view.back(), knee.commanded);
    });
  }
  ASSERT_EQ(live_view.size(), 5u);
  std::ifstream in(file);
  std::string header;
  std::getline(in, header);
  std::vector<std::string> columns;
  std::stringstream header_cells(header);
  for (std::string cell; std::getline(header_cells, cell, ',');) columns.push_back(cell);
  const auto column = std::find(columns.begin(), columns.end(), "knee.commanded_rad");
  ASSERT_NE(column, columns.end()) << header;
  std::size_t row = 0;
  for (std::string line; std::getline(in, line); ++row) {
    std::vector<std::string> cells;
    std::stringstream line_cells(line);
    for (std::string cell; std::getline(line_cells, cell, ',');) cells.push_back(cell);
    const double in_csv = std::stod(cells.at(static_cast<std::size_t>(column - columns.begin())));
    EXPECT_NEAR(in_csv, live_view[row], 1e-6 * std::abs(live_view[row])) << row;
    EXPECT_GT(std::abs(live_view[row] - law_without_blend[row]), 1e-3)
        << "rad: the blend is active, its command is not q_des + c (row " << row << ")";
  }
  EXPECT_EQ(row, 5u);
  std::filesystem::remove(file);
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

// The knee's |desired - measured| and desired position in the newest telemetry row (rad).
struct KneeRow {
  double desired = 0;
  double measured = 0;
};
KneeRow newest_knee_row(core::ControlLoop& loop) {
  KneeRow knee;
  loop.telemetry().drain([&](const core::TelemetryRow& row) {
    knee = KneeRow{row.joints[kKnee].desired, row.joints[kKnee].measured};
  });
  return knee;
}

// motion.start on_request (and every start after an unclean stop): the loop runs with the drives
// not armed, and nothing is commanded until an operator arms; then every joint holds where it is —
// also where someone moved it meanwhile — and the motion starts only when asked, from there.
TEST(ControlLoop, AWaitingRunDrivesNothingUntilArmedThenHoldsWhereTheJointsAre) {
  LoopRig rig({}, /*armed=*/false);
  rig.run(250);
  EXPECT_EQ(rig.loop.drives(), hal::Drives::kDisarmed);
  EXPECT_TRUE(rig.loop.motion_waiting());
  EXPECT_FALSE(rig.loop.motion_running());
  EXPECT_EQ(rig.backend.sent[kKnee], 0.0);
  EXPECT_EQ(rig.backend.sent[kHip], 0.0);
  rig.loop.request_motion(true);  // the drives are off: ignored, never kept for later
  rig.run(250);
  EXPECT_TRUE(rig.loop.motion_waiting());

  rig.backend.pushed = 0.3;  // the knee was moved by hand while the drives were off
  rig.run(10);
  rig.loop.request_drives(true);
  rig.run(1);
  EXPECT_EQ(rig.loop.drives(), hal::Drives::kArmed);
  const double holding = rig.run_and_watch_knee(250);
  const KneeRow held = newest_knee_row(rig.loop);
  EXPECT_TRUE(rig.loop.motion_waiting());
  EXPECT_NEAR(held.desired, held.measured, 0.01) << "it holds where it was found";
  EXPECT_NEAR(held.desired, 0.3, 0.01);
  // Measured 0 V; 24 V (the limit) when it holds the posture it had at the start instead.
  EXPECT_LT(holding, 1.0) << "V: arming holds, it does not move the joint";

  rig.loop.request_motion(true);
  rig.run(5);
  EXPECT_NEAR(newest_knee_row(rig.loop).desired, 0.3, 0.01) << "the settle starts where it holds";
  rig.run(125 + kTicksPerCycle + 10);
  EXPECT_FALSE(rig.loop.motion_waiting());
  EXPECT_TRUE(rig.loop.motion_running());
  EXPECT_EQ(rig.knee_frozen_per_cycle(), (std::vector<bool>{true}));
}

// After a crash the boards answer with their watchdog latched, so every sample is invalid until
// arming clears it: the first valid sample may come with the drives already armed. The held
// posture is still where the joint is then, not a posture from before (seen in the vcan guest:
// the joints blended to the rest posture on `jointctl arm`).
TEST(ControlLoop, AJointFirstValidAsTheDrivesArmIsHeldWhereItIs) {
  LoopRig rig({}, /*armed=*/false);
  rig.backend.failing = true;  // the knee's board latched: no valid sample while disarmed
  rig.backend.pushed = 0.3;    // and the knee is not where the motion would put it
  rig.run(250);
  ASSERT_TRUE(rig.loop.motion_waiting());
  rig.loop.request_drives(true);
  rig.backend.failing = false;  // valid from the tick the drives arm
  rig.run(1);
  ASSERT_EQ(rig.loop.drives(), hal::Drives::kArmed);
  const double holding = rig.run_and_watch_knee(250);
  const KneeRow held = newest_knee_row(rig.loop);
  EXPECT_NEAR(held.desired, 0.3, 0.01) << "it holds where it was first seen";
  EXPECT_NEAR(held.measured, 0.3, 0.01);
  EXPECT_LT(holding, 1.0) << "V: arming holds, it does not move the joint";
}

TEST(ControlLoop, DisarmingMidMotionStopsTheMotorsAndTheMotionWaitsForAStart) {
  LoopRig rig;
  rig.run(125 + kTicksPerCycle / 2);
  ASSERT_TRUE(rig.loop.motion_running());
  ASSERT_NE(rig.backend.sent[kKnee], 0.0);
  rig.loop.request_drives(false);
  double largest = 0;
  for (int t = 0; t < 250; ++t) {
    rig.loop.tick();
    largest =
        std::max({largest, std::abs(rig.backend.sent[kKnee]), std::abs(rig.backend.sent[kHip])});
  }
  EXPECT_EQ(largest, 0.0) << "V, from the tick that took the request";
  EXPECT_EQ(rig.loop.drives(), hal::Drives::kDisarmed);
  EXPECT_TRUE(rig.loop.motion_waiting());
  EXPECT_FALSE(rig.loop.motion_running());
  EXPECT_TRUE(rig.knee_frozen_per_cycle().empty()) << "the cycle cut short is not recorded";

  rig.loop.request_drives(true);
  rig.run(50);
  EXPECT_TRUE(rig.loop.motion_waiting()) << "arming again does not restart the motion";
  rig.loop.request_motion(true);
  rig.run(125 + kTicksPerCycle + 10);
  EXPECT_TRUE(rig.loop.motion_running());
  EXPECT_EQ(rig.knee_frozen_per_cycle(), (std::vector<bool>{true}));
}

std::vector<core::JointFaultEvent> fault_events(core::ControlLoop& loop) {
  std::vector<core::JointFaultEvent> events;
  loop.joint_fault_events().drain([&](const core::JointFaultEvent& e) { events.push_back(e); });
  return events;
}

// Issue 12: a duplicated status gave the knee a NaN velocity and its PI held -2.2 V for 7.8 s.
TEST(ControlLoop, ANonFiniteMeasurementZeroesThatMotorOnlyIsCountedOnceAndRecovers) {
  LoopRig rig;
  const int onset = 125 + kTicksPerCycle + 200;  // phase 0.4 of cycle 1, as recover() above
  rig.run(onset);
  ASSERT_NE(rig.backend.sent[kKnee], 0.0);
  rig.backend.not_a_number = true;
  double knee = 0;
  double hip = 0;
  for (int t = 0; t < 50; ++t) {
    rig.loop.tick();
    knee = std::max(knee, std::abs(rig.backend.sent[kKnee]));
    hip = std::max(hip, std::abs(rig.backend.sent[kHip]));
  }
  EXPECT_EQ(knee, 0.0) << "V: no held voltage";
  EXPECT_GT(hip, 0.1) << "V: the hip runs on";
  EXPECT_EQ(rig.loop.counters().non_finite_faults, 1u) << "one onset";
  rig.backend.not_a_number = false;
  rig.run(50);
  EXPECT_NE(rig.backend.sent[kKnee], 0.0);
  EXPECT_EQ(rig.loop.counters().non_finite_faults, 1u);
  const std::vector<core::JointFaultEvent> events = fault_events(rig.loop);
  ASSERT_EQ(events.size(), 2u);
  EXPECT_EQ(events[0].joint, kKnee);
  EXPECT_EQ(events[0].cause, core::NonFinite::kMeasurement);
  EXPECT_NEAR(events[0].time, onset * 0.004, 1e-9);
  EXPECT_EQ(events[1].cause, core::NonFinite::kNone) << "valid again";
  EXPECT_NEAR(events[1].time, events[0].time + 0.2, 0.021) << "by the next trajectory tick";
  rig.run(125 + 4 * kTicksPerCycle + 10 - (onset + 100));
  EXPECT_EQ(rig.knee_frozen_per_cycle(), (std::vector<bool>{true, true, false, false}))
      << "the cycle of the fault is not learned from";
}

TEST(ControlLoop, AServoWithANonFiniteOrInvalidSampleHoldsItsLastTarget) {
  LoopRig rig({}, true, kElbow);
  rig.run(125 + kTicksPerCycle / 4);
  for (const bool not_a_number : {true, false}) {
    rig.backend.not_a_number = not_a_number;
    rig.backend.failing = !not_a_number;
    rig.run(5);
    const double target = rig.backend.sent[kElbow];
    for (int t = 0; t < 100; ++t) {
      rig.loop.tick();
      ASSERT_EQ(rig.backend.sent[kElbow], target) << t;
    }
    rig.backend.not_a_number = false;
    rig.backend.failing = false;
    rig.run(50);
    EXPECT_NE(rig.backend.sent[kElbow], target) << "it follows its motion again";
  }
  EXPECT_EQ(rig.loop.counters().non_finite_faults, 1u) << "an invalid sample is not a NaN";
}

TEST(ControlLoop, ANonFiniteCorrectionOrControllerOutputZeroesThatJointsMotor) {
  LoopRig rig({}, true, kKnee, /*poisoned=*/true);
  rig.run(125 + kTicksPerCycle / 4);
  ASSERT_NE(rig.backend.sent[kKnee], 0.0);
  ASSERT_NE(rig.backend.sent[kHip], 0.0);
  Poison::correction = true;
  Poison::output = true;
  double knee = 0;
  double hip = 0;
  for (int t = 0; t < 50; ++t) {
    rig.loop.tick();
    if (t >= 4) knee = std::max(knee, std::abs(rig.backend.sent[kKnee]));
    hip = std::max(hip, std::abs(rig.backend.sent[kHip]));
  }
  Poison::correction = false;
  Poison::output = false;
  EXPECT_EQ(knee, 0.0) << "V, from the trajectory tick that found the NaN correction";
  EXPECT_EQ(hip, 0.0) << "V, from the tick its velocity loop gave NaN";
  rig.run(50);
  EXPECT_NE(rig.backend.sent[kKnee], 0.0);
  EXPECT_NE(rig.backend.sent[kHip], 0.0);
  EXPECT_EQ(rig.loop.counters().non_finite_faults, 2u);
  std::vector<core::NonFinite> onsets;
  for (const core::JointFaultEvent& e : fault_events(rig.loop)) {
    if (e.cause != core::NonFinite::kNone) onsets.push_back(e.cause);
  }
  // The knee's at the trajectory tick, the hip's in the velocity loop that follows it.
  EXPECT_EQ(onsets, (std::vector{core::NonFinite::kCorrection, core::NonFinite::kMotorCommand}));
}

}  // namespace
}  // namespace jointd
