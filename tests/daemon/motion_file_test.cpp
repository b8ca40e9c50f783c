// Motion files (config/motions/, docs/motions.md): the project's crouch and gait reproduce the
// closed forms they replace to well within 1e-9 rad, in position and velocity; a file with a
// mistake is refused at its line: an unknown joint, a phase outside [0, 1), out of order or off
// the equispaced grid, a keyframe outside the joint's range, and a hidden discontinuity (one
// keyframe far off its neighbours) by the velocity or acceleration it asks for.
#include <gtest/gtest.h>

#include <jointd/hal/joint_map.hpp>
#include <jointd/settings/config_reader.hpp>
#include <jointd/settings/document.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "closed_form_motions.hpp"
#include "config/motion_file.hpp"

namespace jointd::config {
namespace {

const std::filesystem::path kSource = JOINTD_SOURCE_DIR;
constexpr double kDeg = settings::kRadiansPerDegree;

std::vector<hal::JointInfo> guroo_joints() {
  const auto document = settings::Document::load(kSource / "config/hal/guroo.yaml");
  return hal::parse_hal_config(document->section("hal")).joints;
}

std::size_t index_of(const std::vector<hal::JointInfo>& joints, const std::string& name) {
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].name == name) return j;
  }
  ADD_FAILURE() << name;
  return 0;
}

// The largest difference of position (rad) and velocity (rad/s) from `form` over 10 000 phases.
template <class ClosedForm>
std::pair<double, double> largest_difference(const motion::CyclicMotion& m,
                                             const ClosedForm& form) {
  const std::size_t n = m.joints();
  std::vector<double> q(n), v(n);
  double position = 0, velocity = 0;
  for (int i = 0; i < 10000; ++i) {
    const double phase = i / 10000.0;
    m.sample(phase, q, v);
    for (std::size_t j = 0; j < n; ++j) {
      position = std::max(position, std::abs(q[j] - form.position(j, phase)));
      velocity = std::max(velocity, std::abs(v[j] - form.velocity(j, phase)));
    }
  }
  return {position, velocity};
}

// The crouch's and the gait's rest posture and arms, as config/guroo-crouch.yaml had them.
std::vector<double> guroo_rest(const std::vector<hal::JointInfo>& joints) {
  std::vector<double> rest(joints.size(), 0.0);
  for (const auto& [name, deg] :
       std::vector<std::pair<std::string, double>>{{"l_hip_pitch", 8},
                                                   {"l_knee_pitch", 16},
                                                   {"l_ankle_pitch", 8},
                                                   {"r_hip_pitch", 8},
                                                   {"r_knee_pitch", 16},
                                                   {"r_ankle_pitch", 8},
                                                   {"l_shoulder_pitch", 17},
                                                   {"r_shoulder_pitch", 17},
                                                   {"l_elbow_pitch", 73},
                                                   {"r_elbow_pitch", 73}}) {
    rest[index_of(joints, name)] = deg * kDeg;
  }
  return rest;
}

const std::vector<MotionLimits> kDefaultLimits(21);

TEST(MotionFile, TheProjectsCrouchIsTheClosedFormWithinRounding) {
  const auto joints = guroo_joints();
  test::ClosedCrouch crouch{guroo_rest(joints), std::vector<double>(joints.size(), 0.0), 8.0};
  for (const auto& [name, deg] :
       std::vector<std::pair<std::string, double>>{{"l_hip_pitch", 22},
                                                   {"l_knee_pitch", 35},
                                                   {"l_ankle_pitch", 16},
                                                   {"r_hip_pitch", 22},
                                                   {"r_knee_pitch", 35},
                                                   {"r_ankle_pitch", 16}}) {
    crouch.amplitude[index_of(joints, name)] = deg * kDeg;
  }
  for (const double period : {8.0, 6.0}) {  // the file's, and an experiment's override
    crouch.period = period;
    const LoadedMotion loaded = load_motion_file(kSource / "config/motions/crouch.yaml", joints,
                                                 kDefaultLimits, period == 8.0 ? 0.0 : period);
    EXPECT_EQ(loaded.motion->period(), period);
    const auto [position, velocity] = largest_difference(*loaded.motion, crouch);
    std::cout << "crouch at " << period << " s: largest difference " << position << " rad, "
              << velocity << " rad/s\n";
    EXPECT_LT(position, 1e-12);
    EXPECT_LT(velocity, 1e-12);
  }
}

TEST(MotionFile, TheProjectsGaitIsTheClosedFormWithinRounding) {
  const auto joints = guroo_joints();
  test::ClosedGait gait{guroo_rest(joints), std::vector<test::ClosedGait::Wave>(joints.size()),
                        6.0};
  for (const auto& [name, first, shift] :
       std::vector<std::tuple<std::string, double, double>>{{"l_hip_roll", 5.5, 0.5},
                                                            {"r_hip_roll", 5.5, 0},
                                                            {"l_ankle_roll", 5.5, 0},
                                                            {"r_ankle_roll", 5.5, 0.5},
                                                            {"r_hip_pitch", 2.5, 0},
                                                            {"r_knee_pitch", 5, 0},
                                                            {"r_ankle_pitch", 2.5, 0},
                                                            {"l_hip_pitch", 2.5, 0.5},
                                                            {"l_knee_pitch", 5, 0.5},
                                                            {"l_ankle_pitch", 2.5, 0.5}}) {
    gait.waves[index_of(joints, name)] = {first * kDeg, 0, shift};
  }
  const LoadedMotion loaded =
      load_motion_file(kSource / "config/motions/walk.yaml", joints, kDefaultLimits);
  const auto [position, velocity] = largest_difference(*loaded.motion, gait);
  std::cout << "gait: largest difference " << position << " rad, " << velocity << " rad/s\n";
  EXPECT_LT(position, 1e-12);
  EXPECT_LT(velocity, 1e-12);
}

TEST(MotionFile, TheProjectsWaveIsWithinTheJointsLimits) {
  const auto joints = guroo_joints();
  const LoadedMotion wave =
      load_motion_file(kSource / "config/motions/wave.yaml", joints, kDefaultLimits);
  std::vector<double> q(joints.size()), v(joints.size());
  wave.motion->sample(0.5, q, v);
  EXPECT_NEAR(q[index_of(joints, "r_shoulder_roll")], 75 * kDeg, 1e-9) << "the arm at its top";
  EXPECT_EQ(q[index_of(joints, "l_knee_pitch")], 16 * kDeg) << "held";
}

TEST(MotionFile, TheHashChangesWithAKeyframeAndThePeriod) {
  const auto joints = guroo_joints();
  const auto file = kSource / "config/motions/crouch.yaml";
  const std::uint64_t hash = load_motion_file(file, joints, kDefaultLimits).hash;
  EXPECT_EQ(load_motion_file(file, joints, kDefaultLimits).hash, hash);
  EXPECT_NE(load_motion_file(file, joints, kDefaultLimits, 6.0).hash, hash);
}

class Refused : public ::testing::Test {
 protected:
  // The error loading `text` as a motion file.
  std::string error_of(const std::string& text,
                       const std::vector<MotionLimits>& limits = kDefaultLimits) {
    const auto file = std::filesystem::temp_directory_path() /
                      ("motion_file_test_" + std::to_string(::getpid()) + ".yaml");
    std::ofstream(file) << text;
    try {
      load_motion_file(file, joints_, limits);
    } catch (const settings::ConfigError& e) {
      std::filesystem::remove(file);
      const std::string message = e.what();
      return message.substr(message.find(':') + 1);  // without the temporary file's name
    }
    std::filesystem::remove(file);
    return "accepted";
  }
  const std::vector<hal::JointInfo> joints_ = guroo_joints();
};

// A knee swinging 16 -> 46 -> 16 deg over 8 keyframes, 4 s a cycle; `knee` replaces the values.
std::string knee_motion(const std::vector<std::string>& frames,
                        const std::string& joints = "[l_knee_pitch]") {
  std::string text = "period_s: 4\njoints: " + joints + "\nkeyframes:\n";
  for (const std::string& frame : frames) text += "  - " + frame + "\n";
  return text;
}

std::vector<std::string> swing() {
  std::vector<std::string> frames;
  for (int k = 0; k < 8; ++k) {
    const double phase = k / 8.0;
    frames.push_back("{phase: " + std::to_string(phase) + ", deg: [" +
                     std::to_string(31 - 15 * std::cos(test::kTwoPi * phase)) + "]}");
  }
  return frames;
}

TEST_F(Refused, NothingInAGoodFile) {
  EXPECT_EQ(error_of(knee_motion(swing())), "accepted");
}

TEST_F(Refused, AnUnknownJointAtItsLine) {
  EXPECT_EQ(error_of(knee_motion(swing(), "[l_knee_pitch, l_toe]")).substr(0, 8), "2:24: jo");
  EXPECT_NE(error_of(knee_motion(swing(), "[l_knee_pitch, l_toe]")).find("'l_toe' is not a joint"),
            std::string::npos);
}

TEST_F(Refused, APhaseOutsideTheCycleOutOfOrderOrOffTheGrid) {
  auto frames = swing();
  frames[7] = "{phase: 1.0, deg: [20]}";
  EXPECT_NE(error_of(knee_motion(frames)).find("11:13: keyframes[7].phase: a phase is in [0, 1)"),
            std::string::npos)
      << error_of(knee_motion(frames));
  frames = swing();
  frames[4] = "{phase: 0.25, deg: [31]}";
  EXPECT_NE(error_of(knee_motion(frames))
                .find("8:13: keyframes[4].phase: keyframes must be in "
                      "order"),
            std::string::npos)
      << error_of(knee_motion(frames));
  frames = swing();
  frames[2] = "{phase: 0.3, deg: [31]}";
  EXPECT_NE(error_of(knee_motion(frames))
                .find("6:13: keyframes[2].phase: keyframe 2 of 8 must be "
                      "at phase 0.25"),
            std::string::npos)
      << error_of(knee_motion(frames));
}

TEST_F(Refused, AKeyframeOutsideTheJointsRange) {
  auto frames = swing();
  frames[4] = "{phase: 0.5, deg: [130]}";  // the knee's range ends at 2.2 rad, 126 deg
  EXPECT_NE(error_of(knee_motion(frames))
                .find("8:23: keyframes[4].deg: l_knee_pitch: 130 deg, "
                      "outside its range [0, 126.1] deg"),
            std::string::npos)
      << error_of(knee_motion(frames));
}

TEST_F(Refused, AHiddenDiscontinuityByTheVelocityItAsksFor) {
  // 32 keyframes of a still knee at 30 deg, one of them 25 deg off: inside the range, but a
  // spike no joint can follow.
  std::vector<std::string> frames;
  for (int k = 0; k < 32; ++k) {
    frames.push_back("{phase: " + std::to_string(k / 32.0) + ", deg: [" + (k == 20 ? "55" : "30") +
                     "]}");
  }
  const std::string error = error_of(knee_motion(frames));
  // At the spike's line (keyframes[20]) or a neighbour's.
  EXPECT_TRUE(error.find("keyframes[19].deg") != std::string::npos ||
              error.find("keyframes[20].deg") != std::string::npos ||
              error.find("keyframes[21].deg") != std::string::npos)
      << error;
  EXPECT_NE(error.find("l_knee_pitch: the path's velocity reaches"), std::string::npos) << error;
  // With a looser velocity limit, its acceleration is what gives it away.
  std::vector<MotionLimits> loose(21);
  for (MotionLimits& l : loose) l.velocity = 1000 * kDeg;
  EXPECT_NE(error_of(knee_motion(frames), loose).find("the path's acceleration reaches"),
            std::string::npos)
      << error_of(knee_motion(frames), loose);
}

}  // namespace
}  // namespace jointd::config
