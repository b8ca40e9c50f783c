// The experiments of docs/results.md, shortened to 14 crouch cycles, through the jointd binary:
// the poorly tuned baseline is in the paper's range, the project's default FAM lowers the knee's
// and the pitch joints' steady-state error by more than 30 % and the robot stands, the paper's FAM
// without its actuator queue topples the robot, a leak that fades as the crouch repeats takes
// its knee to 0.1 deg, the rolls learning with a FAM of their own leave every leg joint of a
// step below learning off, the supervisor's slow-down lets the paper's FAM learn for 60 cycles
// without a fall and leaves the default learners alone, and a lockstep run repeats exactly.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>

#include <unistd.h>

#include "jointd_run.hpp"

namespace {

const std::filesystem::path kExperiments =
    std::filesystem::path(JOINTD_SOURCE_DIR) / "config/experiments";
constexpr int kCycles = 14;
constexpr double kDuration = 2 + kCycles * 8;  // the settle, then 8 s crouch cycles

nlohmann::json run(const std::string& experiment) {
  return jointd::test::run_jointd(kExperiments / (experiment + ".yaml"), kDuration);
}

double steady(const nlohmann::json& report, const std::string& joint) {
  return jointd::test::steady_rms(report, joint);
}

// Mean of the squared steady-state RMS over the six hip, knee and ankle pitch joints (deg²).
double pitch_mean_square(const nlohmann::json& report) {
  double sum = 0;
  for (const char* side : {"l_", "r_"}) {
    for (const char* joint : {"hip_pitch", "knee_pitch", "ankle_pitch"}) {
      const double rms = steady(report, std::string(side) + joint);
      sum += rms * rms;
    }
  }
  return sum / 6;
}

// Each run once per test process (ctest runs every test in its own).
const nlohmann::json& off() {
  static const nlohmann::json report = run("crouch-off");
  return report;
}
const nlohmann::json& fam() {
  static const nlohmann::json report = run("crouch-fam");
  return report;
}

TEST(Experiments, DefaultFamLowersKneeAndPitchErrorsAndTheRobotStands) {
  ASSERT_EQ(off()["cycles"], kCycles);
  ASSERT_EQ(fam()["cycles"], kCycles);
  EXPECT_FALSE(off()["fell"].get<bool>());
  EXPECT_FALSE(fam()["fell"].get<bool>());
  // The poorly tuned baseline is in the paper's range: knee 2-4 deg, hip and ankle well below.
  const double knee_off = steady(off(), "l_knee_pitch");
  EXPECT_GT(knee_off, 2.0);
  EXPECT_LT(knee_off, 4.0);
  EXPECT_LT(steady(off(), "l_hip_pitch"), 0.5 * knee_off);
  EXPECT_LT(steady(off(), "l_ankle_pitch"), 0.5 * knee_off);
  for (const char* knee : {"l_knee_pitch", "r_knee_pitch"}) {
    EXPECT_LT(steady(fam(), knee), 0.7 * steady(off(), knee))
        << knee << ": off " << steady(off(), knee) << " deg, FAM " << steady(fam(), knee);
  }
  EXPECT_LT(pitch_mean_square(fam()), 0.7 * pitch_mean_square(off()));
}

TEST(Experiments, WithoutTheActuatorQueueThePapersFamTopplesTheRobot) {
  // The paper's FAM at alpha 0.1 per update (its 0.2 topples the robot even with the queue).
  const nlohmann::json queued = run("crouch-fam-paper-slow");
  const nlohmann::json no_queue = run("crouch-fam-paper-slow-noqueue");
  EXPECT_FALSE(queued["fell"].get<bool>());
  EXPECT_LT(steady(queued, "l_knee_pitch"), 0.7 * steady(off(), "l_knee_pitch"));
  // Without the queue the robot falls in cycle 5 (docs/results.md); a plant on which it merely
  // tracks worse must at least double the error.
  EXPECT_TRUE(no_queue["fell"].get<bool>() ||
              pitch_mean_square(no_queue) > 2 * pitch_mean_square(queued))
      << "no queue " << pitch_mean_square(no_queue) << " deg², 12-tick queue "
      << pitch_mean_square(queued);
}

TEST(Experiments, AFadingLeakTakesTheCrouchKneeToATenthOfADegree) {
  // The default FAM's leak scaled by how well the crouch repeats (fam.leak_repeat_ratio): over the
  // experiments' 19 cycles the knee reaches 0.056 deg (docs/results.md, 1); the constant leak
  // leaves it at 0.51 deg.
  constexpr double kNineteenCycles = 2 + 19 * 8;
  const nlohmann::json fading =
      jointd::test::run_jointd(kExperiments / "crouch-fam-fading.yaml", kNineteenCycles);
  EXPECT_FALSE(fading["fell"].get<bool>());
  for (const char* knee : {"l_knee_pitch", "r_knee_pitch"}) {
    EXPECT_LE(steady(fading, knee), 0.1) << knee;
  }
}

// The root of the mean square of a joint's cycle RMS over cycles [first, last).
double cycles_rms(const nlohmann::json& report, const std::string& joint, std::size_t first,
                  std::size_t last) {
  const nlohmann::json& cycles = jointd::test::joint_result(report, joint)["cycle_rms_deg"];
  double sum = 0;
  for (std::size_t c = first; c < last && c < cycles.size(); ++c) {
    sum += cycles[c].get<double>() * cycles[c].get<double>();
  }
  return last > first ? std::sqrt(sum / static_cast<double>(last - first)) : 0.0;
}

// One of docs/results.md's eight stepping gaits (scripts/lib/lockstep_runs.sh, stepping_gait),
// run for 60 cycles with `experiment`'s learners: the rolls sway the pelvis by `sway` deg, the knee
// lifts the foot by `lift` deg (the hip and ankle pitch half of it), a 6 s cycle.
nlohmann::json stepping(const std::string& experiment, double sway, double lift) {
  const std::string stem = "jointd-gait-" + std::to_string(::getpid()) + "-" + experiment + "-" +
                           std::to_string(sway) + "-" + std::to_string(lift);
  const auto motion = std::filesystem::temp_directory_path() / (stem + ".motion.yaml");
  const auto config = std::filesystem::temp_directory_path() / (stem + ".yaml");
  std::ofstream(motion)
      << "period_s: 6\nshape: two_harmonics\njoints:\n"
      << "  l_hip_roll: {first_deg: " << sway << ", shift: 0.5}\n"
      << "  r_hip_roll: {first_deg: " << sway << "}\n"
      << "  l_ankle_roll: {first_deg: " << sway << "}\n"
      << "  r_ankle_roll: {first_deg: " << sway << ", shift: 0.5}\n"
      << "  r_hip_pitch: {rest_deg: 8, first_deg: " << lift / 2 << "}\n"
      << "  r_knee_pitch: {rest_deg: 16, first_deg: " << lift << "}\n"
      << "  r_ankle_pitch: {rest_deg: 8, first_deg: " << lift / 2 << "}\n"
      << "  l_hip_pitch: {rest_deg: 8, first_deg: " << lift / 2 << ", shift: 0.5}\n"
      << "  l_knee_pitch: {rest_deg: 16, first_deg: " << lift << ", shift: 0.5}\n"
      << "  l_ankle_pitch: {rest_deg: 8, first_deg: " << lift / 2 << ", shift: 0.5}\n"
      << "  l_shoulder_pitch: {rest_deg: 17}\n  r_shoulder_pitch: {rest_deg: 17}\n"
      << "  l_elbow_pitch: {rest_deg: 73}\n  r_elbow_pitch: {rest_deg: 73}\n";
  std::ofstream(config) << "include: " << (kExperiments / (experiment + ".yaml")).string()
                        << "\nmotion: {motions: {gait: {file: " << motion.string()
                        << "}}, run: gait}\n";
  nlohmann::json report = jointd::test::run_jointd(config, 2 + 60 * 6);
  std::filesystem::remove(config);
  std::filesystem::remove(motion);
  return report;
}

TEST(Experiments, TheRollsOwnFamKeepsEveryLegJointOfAStepBelowLearningOff) {
  // docs/results.md, 6: with the pitch joints' fading-leak FAM on the rolls as well, the gait of
  // 6 deg sway and lift falls and the one of 5 deg sway and 6 deg lift ends with the left hip roll
  // 0.099 deg above learning off; with the rolls' own FAM (fam-fading-rolls.yaml) every leg joint
  // of both ends below learning off over cycles 40-59 (the closest: 0.044 and 0.040 deg below).
  for (const auto& [sway, lift] : {std::pair{6.0, 6.0}, std::pair{5.0, 6.0}}) {
    const nlohmann::json off = stepping("walk-off", sway, lift);
    const nlohmann::json learned = stepping("walk-fam-fading-rolls", sway, lift);
    ASSERT_FALSE(off["fell"].get<bool>());
    EXPECT_FALSE(learned["fell"].get<bool>()) << "sway " << sway << ", lift " << lift;
    for (const char* side : {"l_", "r_"}) {
      for (const char* joint :
           {"hip_roll", "hip_pitch", "knee_pitch", "ankle_pitch", "ankle_roll"}) {
        const std::string name = std::string(side) + joint;
        EXPECT_LT(cycles_rms(learned, name, 40, 60), cycles_rms(off, name, 40, 60))
            << name << ", sway " << sway << ", lift " << lift;
      }
    }
  }
}

TEST(Experiments, TheSlowDownLetsThePapersFamLearnWithoutAFall) {
  // The paper's FAM, literal, under the supervisor as fam-default.yaml sets it, the slow-down
  // included: 60 crouch cycles standing, the knee over cycles 40-59 at least the paper's 34 % below
  // learning off's (measured: 1.857 against 2.965 deg, -37.3 %; without the slow-down the balance
  // guard's second hold is final and leaves it at 2.727 deg), never at the edge (11.2 mm at least).
  const nlohmann::json slowed =
      jointd::test::run_jointd(kExperiments / "crouch-fam-paper-slowed.yaml", 2 + 60 * 8);
  ASSERT_EQ(slowed["cycles"], 60);
  EXPECT_FALSE(slowed["fell"].get<bool>());
  EXPECT_GT(slowed["balance"]["min_margin_mm"].get<double>(), 5.0);
  // Learning off is the same every cycle: its last of 14 is its cycles 40-59.
  const double off_knee = cycles_rms(off(), "l_knee_pitch", kCycles - 1, kCycles);
  for (const char* knee : {"l_knee_pitch", "r_knee_pitch"}) {
    EXPECT_LT(cycles_rms(slowed, knee, 40, 60), 0.66 * off_knee) << knee << ", off " << off_knee;
  }
}

TEST(Experiments, TheSlowDownLeavesTheDefaultLearnersAlone) {
  // The default FAM and the ILC, whose configs have the slow-down on, where its opt-in triggers
  // would slow them (docs/results.md, 11): the crouch (the ankle's error rises while the knee
  // learns), the 5 kg load (its transient shrinks the margin) and stepping (errors that rise
  // cycle to cycle; measured, halvings with slow_on_rise / slow_on_shrink: FAM 8/0, 12/24, 9/0,
  // ILC 8/0, 10/24, 17/0). The guard
  // never holds them, so they learn at their own rate throughout (every figure is the slow-down
  // off's, to the digit, over 19 and 60 cycles).
  for (const char* motion :
       {"crouch-fam", "ilc-crouch", "load-fam", "ilc-load", "walk-fam", "ilc-walk"}) {
    const bool stepping = std::string(motion).ends_with("walk");
    const double duration = stepping ? 2 + 12 * 6 : 2 + 8 * 8;  // past the rises and the load
    const nlohmann::json report =
        jointd::test::run_jointd(kExperiments / (std::string(motion) + ".yaml"), duration);
    EXPECT_FALSE(report["fell"].get<bool>()) << motion;
    EXPECT_EQ(report["supervisor"]["slowdowns"].get<int>(), 0) << motion;
    EXPECT_EQ(report["supervisor"]["balance_trend_holds"].get<int>() +
                  report["supervisor"]["balance_fall_holds"].get<int>(),
              0)
        << motion;
  }
}

// The crouch with the default FAM's actuator queue on `auto`, the simulated bus `bus_ticks` joint
// periods late each way, for the settle and eight cycles: the loop's answer to the learned
// correction, cycle against cycle, taken when it explains the error's change (the knees' and the
// hips' by cycle 4 or 5, the ankles' by cycle 7, at 66 s; until then the learner uses its default).
// Each joint's delay (ticks).
std::map<std::string, double> measured_delays(int bus_ticks) {
  const auto config =
      std::filesystem::temp_directory_path() / ("jointd-auto-delay-" + std::to_string(::getpid()) +
                                                "-" + std::to_string(bus_ticks) + ".yaml");
  std::ofstream(config) << "include: " << (kExperiments / "crouch-fam-auto.yaml").string()
                        << "\nhal: {sim: {can: {sensor_delay_ticks: " << bus_ticks
                        << ", command_latency_ticks: " << bus_ticks << "}}}\n";
  const nlohmann::json report = jointd::test::run_jointd(config, 2 + 8 * 8 + 1);
  std::filesystem::remove(config);
  std::map<std::string, double> delays;
  for (const auto& e : report["delay_estimates"]) {
    delays[e["joint"].get<std::string>()] = e["delay_ticks"].get<double>();
  }
  return delays;
}

TEST(Experiments, TheMeasuredActuatorDelayIsTheSweepsBestQueueToATick) {
  // docs/results.md, 14: the queues within 1 % of the best steady RMS of the leak-free FAM (the
  // learner whose figures the queue moves): the knee's of the sweep of every joint's queue at once
  // (its pitch mean square is the knee's), 12-14 at 0-4 periods each way; the hip's and the
  // ankle's with only that pair's queue swept, the others at 12. The estimate must be within a
  // tick of them with the bus at 0 and 4 periods each way (at 6 the robot falls in the settle
  // whatever learns: the ankle's loop rings). The ankles answer their own correction in 4 ticks
  // (their position gain is 30, the knee's 10) and do best at 10-12: what they use is the FAM's
  // floor, the spacing of its 36 phase sets over the 400-tick cycle (11); without it, 4.
  const std::map<int, std::map<std::string, std::pair<double, double>>> best_queues{
      {0, {{"hip_pitch", {10, 12}}, {"knee_pitch", {12, 14}}, {"ankle_pitch", {10, 12}}}},
      {4, {{"hip_pitch", {11, 13}}, {"knee_pitch", {12, 14}}, {"ankle_pitch", {10, 12}}}}};
  for (const auto& [bus, best] : best_queues) {
    const std::map<std::string, double> measured = measured_delays(bus);
    ASSERT_EQ(measured.size(), 6u) << "every learning joint measures its delay";
    for (const auto& [joint, ticks] : measured) {
      const auto& [low, high] = best.at(joint.substr(2));
      EXPECT_LE(std::abs(ticks - std::clamp(ticks, low, high)), 1.0)
          << joint << " with " << bus << " periods each way: " << ticks << " ticks, best " << low
          << "-" << high;
    }
  }
}

TEST(Experiments, ALockstepRunRepeatsExactly) {
  const nlohmann::json again = run("crouch-fam");
  for (std::size_t j = 0; j < again["joints"].size(); ++j) {
    EXPECT_EQ(again["joints"][j]["cycle_rms_deg"], fam()["joints"][j]["cycle_rms_deg"])
        << again["joints"][j]["name"];
  }
  EXPECT_EQ(again["cycle_summary"], fam()["cycle_summary"]);
}

}  // namespace
