// Motion files (config/motions/, docs/motions.md): the project's crouch and gait reproduce the
// closed forms they replace to well within 1e-9 rad, in position and velocity; phases as an
// exporter writes them (six digits) or left out are the grid's; keyframes at free `time_s` follow
// a periodic spline through them; a file with a mistake is refused at its line: an unknown
// joint, a phase outside [0, 1), out of order or off the equispaced grid, a time outside the
// period, a keyframe outside the joint's range, and a hidden discontinuity (one keyframe far off
// its neighbours) by the velocity or acceleration it asks for, at that keyframe's line.
#include <gtest/gtest.h>

#include <jointd/hal/joint_map.hpp>
#include <jointd/settings/config_reader.hpp>
#include <jointd/settings/document.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "config/motion_file.hpp"
#include "keyframed_motions.hpp"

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

const std::vector<MotionLimits> kDefaultLimits(21);

// The project's motion `name` (config/motions/) and its keyframed twin (tests/daemon/motions/).
std::pair<LoadedMotion, LoadedMotion> shape_and_keyframes(const std::string& name,
                                                          double period_s = 0) {
  const auto joints = guroo_joints();
  return {load_motion_file(kSource / "config/motions" / (name + ".yaml"), joints, kDefaultLimits,
                           period_s),
          load_motion_file(kSource / "tests/daemon/motions" / (name + "-keyframed.yaml"), joints,
                           kDefaultLimits, period_s)};
}

TEST(MotionFile, TheCrouchsShapeIsTheConfigsNumbers) {
  // The rest posture and the depth as the config's `motion` section converted them before
  // motion files: deg * kRadiansPerDegree.
  const auto joints = guroo_joints();
  const LoadedMotion crouch =
      load_motion_file(kSource / "config/motions/crouch.yaml", joints, kDefaultLimits);
  const std::vector<double> rest = crouch.motion->rest_posture();
  EXPECT_EQ(rest[index_of(joints, "l_knee_pitch")], 16 * kDeg);
  EXPECT_EQ(rest[index_of(joints, "r_elbow_pitch")], 73 * kDeg);
  EXPECT_EQ(rest[index_of(joints, "l_hip_roll")], 0.0);
  std::vector<double> q(joints.size()), v(joints.size());
  crouch.motion->sample(0.5, q, v);
  EXPECT_EQ(q[index_of(joints, "l_knee_pitch")], 16 * kDeg + 35 * kDeg);  // 1 - cos pi = 2
  EXPECT_EQ(q[index_of(joints, "l_elbow_pitch")], 73 * kDeg);
}

TEST(MotionFile, TheKeyframedCrouchIsItsShapeWithinRounding) {
  for (const double period : {8.0, 6.0}) {  // the file's, and an experiment's override
    const auto [shape, keyed] = shape_and_keyframes("crouch", period == 8.0 ? 0.0 : period);
    EXPECT_EQ(shape.motion->period(), period);
    EXPECT_EQ(keyed.motion->period(), period);
    const auto [position, velocity] = test::largest_difference(*keyed.motion, *shape.motion, 10000);
    std::cout << "crouch at " << period << " s: largest difference " << position << " rad, "
              << velocity << " rad/s\n";
    EXPECT_LT(position, 1e-12);
    EXPECT_LT(velocity, 1e-12);
  }
}

TEST(MotionFile, TheKeyframedGaitIsItsShapeWithinRounding) {
  const auto [shape, keyed] = shape_and_keyframes("walk");
  const auto [position, velocity] = test::largest_difference(*keyed.motion, *shape.motion, 10000);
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
    try {
      load(text, limits);
    } catch (const settings::ConfigError& e) {
      const std::string message = e.what();
      return message.substr(message.find(':') + 1);  // without the temporary file's name
    }
    return "accepted";
  }
  std::uint64_t hash_of(const std::string& text) { return load(text, kDefaultLimits).hash; }

 private:
  LoadedMotion load(const std::string& text, const std::vector<MotionLimits>& limits) {
    const auto file = std::filesystem::temp_directory_path() /
                      ("motion_file_test_" + std::to_string(::getpid()) + ".yaml");
    std::ofstream(file) << text;
    struct Remove {
      std::filesystem::path file;
      ~Remove() { std::filesystem::remove(file); }
    } remove{file};
    return load_motion_file(file, joints_, limits);
  }

 protected:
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
                     std::to_string(31 - 15 * std::cos(2 * M_PI * phase)) + "]}");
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

TEST_F(Refused, PhasesToSixDigitsOrLeftOutAreTheGrids) {
  // 12 keyframes: 1/12 is 0.083333 to six digits, 3.3e-7 off the grid.
  std::vector<std::string> exported, bare;
  for (int k = 0; k < 12; ++k) {
    const std::string deg = std::to_string(31 - 15 * std::cos(2 * M_PI * k / 12.0));
    char phase[16];
    std::snprintf(phase, sizeof phase, "%.6f", k / 12.0);
    exported.push_back(std::string("{phase: ") + phase + ", deg: [" + deg + "]}");
    bare.push_back("{deg: [" + deg + "]}");
  }
  ASSERT_EQ(error_of(knee_motion(exported)), "accepted");
  ASSERT_EQ(error_of(knee_motion(bare)), "accepted");
  EXPECT_EQ(hash_of(knee_motion(exported)), hash_of(knee_motion(bare))) << "the same motion";
  exported[5] = "{phase: 0.416670, deg: [31]}";  // 3.3e-6 off 5/12
  EXPECT_NE(error_of(knee_motion(exported))
                .find("keyframes[5].phase: keyframe 5 of 12 must be at phase 0.416667 (within "
                      "1e-06 of a cycle)"),
            std::string::npos)
      << error_of(knee_motion(exported));
  EXPECT_NE(error_of(knee_motion(exported)).find("take `time_s`"), std::string::npos);
}

// A shoulder's time-stamped keyframes at free spacing over a 4 s cycle: `{time_s: t, deg: [d]}`.
std::string stamped(const std::vector<std::pair<double, double>>& frames) {
  std::string text = "period_s: 4\njoints: [r_shoulder_roll]\nkeyframes:\n";
  for (const auto& [time, deg] : frames) {
    text += "  - {time_s: " + std::to_string(time) + ", deg: [" + std::to_string(deg) + "]}\n";
  }
  return text;
}

TEST_F(Refused, TimeStampedKeyframesFollowAPeriodicSplineThroughThem) {
  // 20 + 20 sin(2 pi t / 4) at 13 uneven times: the spline goes through each, is continuous in
  // position, velocity and acceleration across the cycle's end, and near the sine between.
  const std::vector<double> times{0.0,  0.13, 0.5, 0.61, 1.0,  1.4, 1.45,
                                  2.05, 2.5,  2.9, 3.1,  3.55, 3.8};
  std::vector<std::pair<double, double>> frames;
  const auto sine = [](double t) { return 20 + 20 * std::sin(2 * M_PI * t / 4); };
  for (const double t : times) frames.emplace_back(t, sine(t));
  const auto file = std::filesystem::temp_directory_path() /
                    ("motion_file_stamped_" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << stamped(frames);
  const LoadedMotion loaded = load_motion_file(file, joints_, kDefaultLimits);
  std::filesystem::remove(file);
  const std::size_t shoulder = index_of(joints_, "r_shoulder_roll");
  std::vector<double> q(joints_.size()), v(joints_.size()), a(joints_.size());
  for (const auto& [time, deg] : frames) {
    loaded.motion->sample(time / 4, q, v);
    EXPECT_NEAR(q[shoulder], std::stod(std::to_string(deg)) * kDeg, 1e-12) << time;
  }
  double largest = 0;
  for (int i = 0; i < 4000; ++i) {
    loaded.motion->sample(i / 4000.0, q, v);
    largest = std::max(largest, std::abs(q[shoulder] - sine(i / 1000.0) * kDeg));
  }
  std::cout << "spline through 13 uneven samples of a sine: largest difference " << largest
            << " rad\n";
  EXPECT_LT(largest, 0.5 * kDeg);
  std::vector<double> q1(q), v1(v), a1(a);
  loaded.motion->sample(1 - 1e-9, q, v);
  loaded.motion->sample_acceleration(1 - 1e-9, a);
  loaded.motion->sample(0, q1, v1);
  loaded.motion->sample_acceleration(0, a1);
  EXPECT_NEAR(q[shoulder], q1[shoulder], 1e-8);
  EXPECT_NEAR(v[shoulder], v1[shoulder], 1e-6);
  EXPECT_NEAR(a[shoulder], a1[shoulder], 1e-3);
  EXPECT_NE(hash_of(stamped(frames)), hash_of(stamped({{0, 0}, {1, 30}, {2, 60}, {3, 20}})))
      << "another motion";
}

TEST_F(Refused, TimeStampedKeyframesAreCheckedAtTheirLines) {
  const std::vector<std::pair<double, double>> good{{0, 0}, {0.7, 30}, {1.1, 60}, {2.4, 20}};
  EXPECT_EQ(error_of(stamped(good)), "accepted");
  auto frames = good;
  frames[2].first = 0.5;  // before keyframe 1
  EXPECT_NE(error_of(stamped(frames))
                .find("6:14: keyframes[2].time_s: keyframes must be in order of increasing time"),
            std::string::npos)
      << error_of(stamped(frames));
  frames = good;
  frames[3].first = 4;
  EXPECT_NE(error_of(stamped(frames)).find("keyframes[3].time_s: a time is in [0, period_s = 4)"),
            std::string::npos)
      << error_of(stamped(frames));
  std::string mixed = stamped(good);
  mixed.replace(mixed.find("{time_s: 0.700000"), 17, "{phase: 0.25");
  EXPECT_NE(error_of(mixed).find("keyframes[1]: every keyframe of a file is at a `time_s`"),
            std::string::npos)
      << error_of(mixed);
  // 30 deg in 0.1 s and back: far beyond 180 deg/s, blamed on the keyframe that jumps.
  frames = {{0, 0}, {0.7, 30}, {0.8, 60}, {0.9, 30}, {2.4, 20}};
  EXPECT_NE(error_of(stamped(frames)).find("6:29: keyframes[2].deg: r_shoulder_roll: the path"),
            std::string::npos)
      << error_of(stamped(frames));
  frames = {{0, 0}, {0.7, 30}, {1.1, 150}, {2.4, 20}};
  EXPECT_NE(error_of(stamped(frames)).find("keyframes[2].deg: r_shoulder_roll: 150 deg"),
            std::string::npos)
      << error_of(stamped(frames));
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
  // At the spike's own line (keyframes[20]), not a neighbour's, however it gives itself away.
  std::vector<MotionLimits> loose(21);  // then its acceleration is what does
  for (MotionLimits& l : loose) l.velocity = 1000 * kDeg;
  for (int spike = 17; spike < 24; ++spike) {
    for (std::size_t k = 0; k < frames.size(); ++k) {
      frames[k] = "{phase: " + std::to_string(k / 32.0) + ", deg: [" +
                  (static_cast<int>(k) == spike ? "55" : "30") + "]}";
    }
    const std::string at =
        "keyframes[" + std::to_string(spike) + "].deg: l_knee_pitch: the path's ";
    EXPECT_NE(error_of(knee_motion(frames)).find(at + "velocity reaches"), std::string::npos)
        << error_of(knee_motion(frames));
    EXPECT_NE(error_of(knee_motion(frames), loose).find(at + "acceleration reaches"),
              std::string::npos)
        << error_of(knee_motion(frames), loose);
  }
}

// A knee along `shape` with the parameters `knee`, `period` s a cycle.
std::string shaped_knee(const std::string& shape, const std::string& knee,
                        const std::string& period = "4") {
  return "period_s: " + period + "\nshape: " + shape + "\njoints:\n  l_hip_pitch: {rest_deg: 8}\n" +
         "  l_knee_pitch: " + knee + "\n";
}

TEST_F(Refused, NothingInAGoodShape) {
  EXPECT_EQ(error_of(shaped_knee("raised_cosine", "{rest_deg: 16, amplitude_deg: 35}")),
            "accepted");
  EXPECT_EQ(error_of(shaped_knee("two_harmonics", "{rest_deg: 30, first_deg: 5, shift: 0.5}")),
            "accepted");
}

class ShapeHash : public Refused {};

TEST_F(ShapeHash, FollowsEveryParameterAndTheShape) {
  const std::string knee = "{rest_deg: 16, amplitude_deg: 35}";
  const std::uint64_t hash = hash_of(shaped_knee("raised_cosine", knee));
  EXPECT_EQ(hash_of(shaped_knee("raised_cosine", knee)), hash);
  EXPECT_NE(hash_of(shaped_knee("raised_cosine", "{rest_deg: 16, amplitude_deg: 34}")), hash);
  EXPECT_NE(hash_of(shaped_knee("two_harmonics", "{rest_deg: 16}")),
            hash_of(shaped_knee("raised_cosine", "{rest_deg: 16}")));
}

TEST_F(Refused, AShapesUnknownParameterOrShape) {
  EXPECT_NE(error_of(shaped_knee("raised_cosine", "{rest_deg: 16, first_deg: 5}"))
                .find("(expected one of: rest_deg, amplitude_deg)"),
            std::string::npos)
      << error_of(shaped_knee("raised_cosine", "{rest_deg: 16, first_deg: 5}"));
  EXPECT_NE(error_of(shaped_knee("raised_cosine", "{rest_deg: 16, first_deg: 5}"))
                .find("joints.l_knee_pitch.first_deg: unknown key"),
            std::string::npos)
      << error_of(shaped_knee("raised_cosine", "{rest_deg: 16, first_deg: 5}"));
  EXPECT_NE(error_of(shaped_knee("square", "{rest_deg: 16}")).find("2:8: shape:"),
            std::string::npos)
      << error_of(shaped_knee("square", "{rest_deg: 16}"));
  EXPECT_NE(error_of(shaped_knee("raised_cosine", "{rest_deg: 16}") + "keyframes: []\n")
                .find("keyframes: unknown key (expected one of: period_s, shape, joints)"),
            std::string::npos);
}

TEST_F(Refused, AShapeLeavingTheJointsRangeAtItsJointsLine) {
  // 100 + 40 deg: beyond the knee's 126 deg at the bottom of the crouch.
  const std::string error =
      error_of(shaped_knee("raised_cosine", "{rest_deg: 100, amplitude_deg: 40}"));
  EXPECT_NE(error.find("5:17: joints.l_knee_pitch: l_knee_pitch: the path reaches near phase "
                       "0.5 140 deg, outside its range"),
            std::string::npos)
      << error;
  EXPECT_NE(error_of(shaped_knee("two_harmonics", "{rest_deg: -5}")).find("rest at -5 deg"),
            std::string::npos);
}

TEST_F(Refused, AShapeTooFastForTheJoint) {
  // 60 deg in 0.5 s: a peak of 60 pi / 0.5 = 377 deg/s.
  const std::string error =
      error_of(shaped_knee("raised_cosine", "{rest_deg: 16, amplitude_deg: 60}", "0.5"));
  EXPECT_NE(error.find("5:17: joints.l_knee_pitch: l_knee_pitch: the path's velocity reaches 377 "
                       "deg/s near phase 0.25"),
            std::string::npos)
      << error;
}

}  // namespace
}  // namespace jointd::config
