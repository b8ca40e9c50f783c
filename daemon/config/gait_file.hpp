// A motion file of `shape: gait` (docs/motions.md, "Gait"): the walking pattern's parameters
// (motion::GaitParameters), planned, solved by the legs' inverse kinematics on the robot's URDF
// and checked when it is loaded. A gait the robot cannot do is refused at the file's line of the
// parameter to change: a foot the legs do not reach or a joint out of its range (step_length_m),
// feet that would pass through each other (step_width_m), a joint faster or harder accelerated
// than its limits allow (step_period_s), a plan that has not settled into a periodic stride
// (start_strides).
#pragma once

#include <jointd/hal/backend.hpp>
#include <jointd/settings/config_reader.hpp>
#include <jointd/settings/fields.hpp>

#include <array>
#include <filesystem>
#include <functional>
#include <memory>
#include <span>

#include "config/motion_file.hpp"
#include "motion/motion.hpp"

namespace jointd::config {

// A gait file's keys besides motion::GaitParameters' fields (docs/configuration.md's section).
inline constexpr std::array kGaitExtraKeys{
    settings::ExtraKey{"shape", "`gait`", "", "this file is a gait"},
    settings::ExtraKey{"hold_deg", "map joint: deg", "0",
                       "the angles of the joints the legs do not move, held"},
    settings::ExtraKey{"hold_integral_per_s", "map joint: 1/s (0 .. 100)", "0",
                       "for the stop's hold's first restart_standing_s the joint's set-point "
                       "moves by this gain times its error, integrated, so a proportional loop "
                       "stands where the plan says; held, then faded out over a restart's "
                       "lead-in"},
};

// `root` the motion file's; `period_s` > 0 replaces the stride's period (two steps);
// `robot_urdf` the config's `hal.urdf`, which the legs are solved on (a `model` key in the file is
// refused: it moved there); every value the learners' tables depend on (the stride's samples, the
// period) goes into `fingerprint`.
std::unique_ptr<motion::CyclicMotion> load_gait(const settings::ConfigReader& root,
                                                std::span<const hal::JointInfo> joints,
                                                std::span<const MotionLimits> limits,
                                                double period_s,
                                                const std::filesystem::path& robot_urdf,
                                                const std::function<void(double)>& fingerprint);

}  // namespace jointd::config
