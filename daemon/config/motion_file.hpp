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
#include <jointd/settings/fields.hpp>

#include <cstdint>
#include <filesystem>
#include <limits>
#include <memory>
#include <span>
#include <tuple>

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

struct LoadedMotion {
  std::unique_ptr<motion::CyclicMotion> motion;
  // Of what the learners' tables depend on: the joints, the shape, every keyframe, held value
  // or shape parameter, the period. Another hash is another motion, whose tables start afresh.
  std::uint64_t hash = 0;
};

// Loads `file`; `period_s` > 0 replaces the file's period (a config's override). `limits` has
// one entry per joint of `joints`; `robot_urdf` is the config's `hal.urdf`, the model a gait's
// legs are solved on.
LoadedMotion load_motion_file(const std::filesystem::path& file,
                              std::span<const hal::JointInfo> joints,
                              std::span<const MotionLimits> limits, double period_s = 0,
                              const std::filesystem::path& robot_urdf = {});

}  // namespace jointd::config
