// Motion files (docs/motions.md): a cyclic motion as keyframes at equispaced phases (their
// `phase` within 1e-6 of a cycle of k / N, or left out), loaded into the periodic interpolant of
// motion/motion.hpp, or as keyframes at free `time_s` (its periodic spline), or as one of the
// shapes the paper's motions were written as (raised_cosine, two_harmonics: parameters per
// joint), validated before anything runs. Each mistake throws ConfigError at the motion file's
// line: an unknown key or joint, a repeated joint, a keyframe phase outside [0, 1), out of order
// or off the equispaced grid, a time outside the period or out of order, a position outside the
// joint's range (hal.joints[].range), and — sampled densely — a path that leaves the range or
// exceeds the joint's velocity or acceleration limit (`motion.limits`), which is how a hidden
// discontinuity shows: at the keyframe far off its neighbours.
//
//   period_s: 8
//   joints: [l_knee_pitch, r_knee_pitch]          # the keyframed joints, the columns of `deg`
//   hold_deg: {l_elbow_pitch: 73}                 # joints held still; every other joint at 0
//   keyframes:
//     - {phase: 0,    deg: [16, 16]}
//     - {phase: 0.25, deg: [33.5, 33.5]}
//     ...
//
//   period_s: 8
//   shape: raised_cosine                          # rest + amplitude (1 - cos 2 pi phase) / 2
//   joints: {l_knee_pitch: {rest_deg: 16, amplitude_deg: 35}, l_elbow_pitch: {rest_deg: 73}}
#pragma once

#include <jointd/hal/backend.hpp>
#include <jointd/settings/config_reader.hpp>
#include <jointd/settings/fields.hpp>

#include <array>
#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <span>
#include <string_view>
#include <tuple>
#include <vector>

#include "motion/motion.hpp"

namespace jointd::config {

// A joint's limits for the motions it follows: `motion.limits.defaults`, then per joint.
struct MotionLimits {
  double velocity = 180 * settings::kRadiansPerDegree;       // rad/s
  double acceleration = 1800 * settings::kRadiansPerDegree;  // rad/s²

  static constexpr auto fields() {
    using S = MotionLimits;
    constexpr double deg = settings::kRadiansPerDegree;
    return std::tuple{
        settings::number("velocity_deg_s", &S::velocity, 0.01, 10000, "deg/s",
                         "the fastest a motion file may move the joint (about half of GuRoo's "
                         "no-load speed at the joint, 400 deg/s, leaving the loop its headroom)",
                         deg),
        settings::number("acceleration_deg_s2", &S::acceleration, 0.01, 1e6, "deg/s²",
                         "the largest acceleration a motion file may ask of the joint", deg),
    };
  }
};

// A keyframed motion file's keys (`shape: keyframes`, the default), read by hand: the reference
// (docs/configuration.md) and the check for unknown keys both take this list.
inline constexpr std::array kKeyframedFileKeys{
    settings::ExtraKey{"period_s", "0.1 .. 600 s", "required unless the config's motion sets it",
                       "one cycle; the config's `period_s` of the motion replaces it (the file's "
                       "`time_s` are in its own period)"},
    settings::ExtraKey{"shape", "`keyframes`", "`keyframes`",
                       "this file is keyframes, or one of the shapes (`raised_cosine`, "
                       "`two_harmonics`, `gait`)"},
    settings::ExtraKey{"joints", "list of joints", "",
                       "the keyframed joints, each once: `deg`'s columns"},
    settings::ExtraKey{"hold_deg", "map joint: deg", "0",
                       "the angles of joints held still; a joint in neither list is at 0"},
    settings::ExtraKey{"keyframes", "list of keyframes", "", "N of them, at least one"},
};

// A keyframe's keys (`keyframes[k]`).
inline constexpr std::array kKeyframeKeys{
    settings::ExtraKey{"phase", "0 .. 1 (excl.)", "k / N",
                       "on the grid: within 1e-6 of a cycle of k / N, increasing"},
    settings::ExtraKey{"time_s", "0 .. `period_s` (excl.) s", "",
                       "instead of `phase` in every keyframe of the file: any spacing, increasing"},
    settings::ExtraKey{"deg", "list of deg", "",
                       "one angle per joint of `joints`, in order, within the joint's range"},
};

// A shaped motion file's keys (`shape: raised_cosine` or `two_harmonics`), besides its joints'
// parameters (RaisedCosineJoint, TwoHarmonicsJoint).
inline constexpr std::array kShapedFileKeys{
    kKeyframedFileKeys[0],
    settings::ExtraKey{"shape", "`raised_cosine` or `two_harmonics`", "", "the shape"},
    settings::ExtraKey{"joints", "map joint: parameters", "",
                       "each moving or held joint's parameters; a joint not named is at 0"},
};

// Both shapes' `rest_deg`: where a joint's cycle starts.
template <class Joint>
constexpr auto rest_field() {
  return settings::number("rest_deg", &Joint::rest, -180, 180, "deg",
                          "the angle at phase 0, within the joint's range",
                          settings::kRadiansPerDegree);
}

// One joint of a `raised_cosine` motion file: rest + amplitude (1 - cos 2 pi phase) / 2.
struct RaisedCosineJoint {
  double rest = 0;       // rad
  double amplitude = 0;  // rad

  static constexpr auto fields() {
    using S = RaisedCosineJoint;
    constexpr double deg = settings::kRadiansPerDegree;
    return std::tuple{
        rest_field<S>(),
        settings::number("amplitude_deg", &S::amplitude, -90, 90, "deg",
                         "the move from rest to phase 0.5, and back", deg),
    };
  }
};

// One joint of a `two_harmonics` motion file: rest + first (sin 2 pi (phase + shift) - sin 2 pi
// shift) + second (sin 4 pi (phase + shift) - sin 4 pi shift).
struct TwoHarmonicsJoint {
  double rest = 0;    // rad
  double first = 0;   // rad
  double second = 0;  // rad
  double shift = 0;   // fraction of a cycle

  motion::TwoHarmonicsMotion::JointWave wave() const noexcept { return {first, second, shift}; }

  static constexpr auto fields() {
    using S = TwoHarmonicsJoint;
    constexpr double deg = settings::kRadiansPerDegree;
    return std::tuple{
        rest_field<S>(),
        settings::number("first_deg", &S::first, -90, 90, "deg", "the first harmonic's amplitude",
                         deg),
        settings::number("second_deg", &S::second, -90, 90, "deg",
                         "the second harmonic's amplitude", deg),
        settings::number("shift", &S::shift, -1, 1, "cycles", "both harmonics' phase shift"),
    };
  }
};

struct LoadedMotion {
  std::unique_ptr<motion::CyclicMotion> motion;
  // Of what the learners' tables depend on: the joints, the shape, every keyframe, held value
  // or shape parameter, the period. Another hash is another motion, whose tables start afresh.
  std::uint64_t hash = 0;
};

// `hold_deg` of a motion file: each joint's held angle (0 unless held), rad, in the joint's range;
// a joint the file moves (`moved`) is refused at its line, `moved_why` saying how.
std::vector<double> held_angles(const settings::ConfigReader& hold,
                                std::span<const std::size_t> moved,
                                std::span<const hal::JointInfo> joints, std::string_view moved_why);

// Loads `file`; `period_s` > 0 replaces the file's period (a config's override). `limits` has
// one entry per joint of `joints`; `robot_urdf` is the config's `hal.urdf`, the model a gait's
// legs are solved on.
LoadedMotion load_motion_file(const std::filesystem::path& file,
                              std::span<const hal::JointInfo> joints,
                              std::span<const MotionLimits> limits, double period_s = 0,
                              const std::filesystem::path& robot_urdf = {});

}  // namespace jointd::config
