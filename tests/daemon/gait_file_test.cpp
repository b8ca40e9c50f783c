// The gait motion kind (docs/motions.md, "Gait"): the preview controller's centre of mass makes the
// cart-table's ZMP follow the plan's; the project's gait (config/motions/gait.yaml) puts the feet
// where the footstep plan says (checked by the URDF's forward kinematics, not the IK that made
// the angles), its stride is one periodic cycle that the lead-in runs into without a step; and a
// gait the robot cannot do is refused at the line of the parameter to change.
#include <gtest/gtest.h>

#include <jointd/hal/joint_map.hpp>
#include <jointd/settings/config_reader.hpp>
#include <jointd/settings/document.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <string>
#include <vector>

#include "config/motion_file.hpp"
#include "kinematics/robot_model.hpp"
#include "motion/gait_motion.hpp"
#include "motion/gait_plan.hpp"
#include "motion/motion_sequencer.hpp"

namespace jointd::config {
namespace {

const std::filesystem::path kSource = JOINTD_SOURCE_DIR;

std::vector<hal::JointInfo> guroo_joints() {
  const auto document = settings::Document::load(kSource / "config/hal/guroo.yaml");
  return hal::parse_hal_config(document->section("hal")).joints;
}

// The project's knees may accelerate twice the default (config/guroo-gait.yaml).
std::vector<MotionLimits> gait_limits(const std::vector<hal::JointInfo>& joints) {
  std::vector<MotionLimits> limits(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].name.find("knee") != std::string::npos) {
      limits[j].acceleration = 3600 * settings::kRadiansPerDegree;
    }
  }
  return limits;
}

TEST(PreviewControl, TheCartTablesZmpFollowsASteppedReference) {
  const double dt = 0.01;
  const motion::PreviewController preview(0.7, 9.81, dt, 160, 1e6);
  std::vector<double> zmp;
  for (int i = 0; i < 600; ++i) zmp.push_back(i < 200 ? 0.0 : (i < 400 ? 0.05 : -0.05));
  std::vector<motion::PreviewState> com;
  preview.track(zmp, com);
  ASSERT_EQ(com.size(), 600u - 160u);
  double worst = 0;
  for (std::size_t i = 0; i < com.size(); ++i) {
    // Away from the reference's jumps (which no finite jerk follows) it tracks within a mm.
    if (std::abs(static_cast<int>(i % 200) - 0) < 15 || i % 200 > 185) continue;
    worst = std::max(worst, std::abs(preview.zmp_of(com[i].com) - zmp[i]));
  }
  EXPECT_LT(worst, 1e-3);
  // The preview moves the centre of mass towards the next reference before it jumps.
  EXPECT_GT(com[190].com[0], 0.005);
}

class ProjectGait : public ::testing::Test {
 protected:
  const std::vector<hal::JointInfo> joints_ = guroo_joints();
  const LoadedMotion loaded_ =
      load_motion_file(kSource / "config/motions/gait.yaml", joints_, gait_limits(joints_), 0,
                       kSource / "config/guroo.urdf");
  const motion::GaitMotion& gait_ = dynamic_cast<const motion::GaitMotion&>(*loaded_.motion);

  // The ankles in the pelvis frame for the motion's angles at `phase`, by forward kinematics.
  std::pair<kinematics::Vector3, kinematics::Vector3> ankles(double phase) const {
    std::vector<double> position(joints_.size()), velocity(joints_.size());
    gait_.sample(phase, position, velocity);
    std::map<std::string, double> angles;
    for (std::size_t j = 0; j < joints_.size(); ++j) angles[joints_[j].name] = position[j];
    const auto model = kinematics::RobotModel::from_file(kSource / "config/guroo.urdf");
    return {model.pose_in_base("l_foot", angles).translation,
            model.pose_in_base("r_foot", angles).translation};
  }
};

TEST_F(ProjectGait, AStrideIsTwoStepsAndItsFeetAreWhereThePlanPutsThem) {
  EXPECT_NEAR(gait_.period(), 1.4, 1e-12);
  EXPECT_GT(gait_.lead_in_s(), 3.5);  // 1 s standing, 4 steps, half a double support
  // Phase 0 is the middle of a double support with the right foot a step ahead; phase 0.5 the
  // mirror image. The pelvis 0.765 m up, each ankle 0.07 m above the floor.
  const auto [left, right] = ankles(0.0);
  EXPECT_NEAR(right.x - left.x, 0.08, 1e-4);
  EXPECT_NEAR(left.y - right.y, 0.13, 1e-4);
  EXPECT_NEAR(left.z, 0.07 - 0.765, 1e-4);
  EXPECT_NEAR(right.z, 0.07 - 0.765, 1e-4);
  const auto [left_half, right_half] = ankles(0.5);
  EXPECT_NEAR(left_half.x - right_half.x, 0.08, 1e-4);
  // Mid-swing of the left foot (single support from 0.05 to 0.45 of the cycle): lifted 3 cm.
  const auto [left_swing, right_stance] = ankles(0.25);
  EXPECT_NEAR(left_swing.z - right_stance.z, 0.03, 1e-4);
  // The planned ZMP is under the stance foot then (its sole's centre, 3 cm ahead of the ankle).
  const motion::GaitPoint point = gait_.planned(0.25);
  EXPECT_EQ(point.support, 2);
  EXPECT_NEAR(point.zmp_x, right_stance.x + 0.03, 1e-3);
  EXPECT_NEAR(point.zmp_y, right_stance.y, 1e-3);
}

// The stabiliser's reference for its divergent component of motion: the plan's centre of mass
// against each ankle is the model's (every link's mass) for the motion's own angles, as the
// balance estimate measures it; and the pendulum's frequency is the plan's CoM height's.
TEST_F(ProjectGait, ThePlansCentreOfMassAgainstEachAnkleIsTheModelsForItsAngles) {
  const auto model = kinematics::RobotModel::from_file(kSource / "config/guroo.urdf");
  std::vector<std::string> names;
  for (const hal::JointInfo& joint : joints_) names.push_back(joint.name);
  const kinematics::JointOrder order = model.order(names);
  std::vector<double> position(joints_.size()), velocity(joints_.size());
  for (const double phase : {0.0, 0.1, 0.25, 0.5, 0.7, 0.9}) {
    gait_.sample(phase, position, velocity);
    const kinematics::Vector3 com = model.centre_of_mass(order, position);
    const auto [left, right] = ankles(phase);
    const motion::GaitPoint point = gait_.planned(phase);
    EXPECT_NEAR(point.com_from_left_x, com.x - left.x, 5e-4) << "phase " << phase;
    EXPECT_NEAR(point.com_from_left_y, com.y - left.y, 5e-4) << "phase " << phase;
    EXPECT_NEAR(point.com_from_right_x, com.x - right.x, 5e-4) << "phase " << phase;
    EXPECT_NEAR(point.com_from_right_y, com.y - right.y, 5e-4) << "phase " << phase;
  }
  gait_.sample(0.0, position, velocity);
  const double height = 0.765 + model.centre_of_mass(order, position).z;
  EXPECT_NEAR(gait_.pendulum_frequency(), std::sqrt(9.81 / height), 0.01);
}

TEST_F(ProjectGait, TheStrideIsPeriodicAndTheLeadInRunsIntoIt) {
  const std::size_t n = joints_.size();
  std::vector<double> start(n), start_v(n), end(n), end_v(n), lead(n), lead_v(n);
  gait_.sample(0.0, start, start_v);
  gait_.sample(1.0 - 1e-9, end, end_v);
  gait_.sample_lead_in(gait_.lead_in_s() - 1e-9, lead, lead_v);
  for (std::size_t j = 0; j < n; ++j) {
    EXPECT_NEAR(start[j], end[j], 1e-6) << joints_[j].name;
    EXPECT_NEAR(start_v[j], end_v[j], 1e-3) << joints_[j].name;
    EXPECT_NEAR(start[j], lead[j], 1e-6) << joints_[j].name;
    EXPECT_NEAR(start_v[j], lead_v[j], 0.02) << joints_[j].name;  // rad/s: a cubic's slope
  }
  // It starts standing still, feet side by side.
  gait_.sample_lead_in(0.0, lead, lead_v);
  for (std::size_t j = 0; j < n; ++j) EXPECT_EQ(lead_v[j], 0.0) << joints_[j].name;
}

TEST_F(ProjectGait, TheStopStepsLeaveTheStrideAndEndStandingStillWithTheFeetSideBySide) {
  const std::size_t n = joints_.size();
  std::vector<double> stride(n), stride_v(n), stop(n), stop_v(n), end(n), end_v(n);
  gait_.sample(0.0, stride, stride_v);
  gait_.sample_lead_out(0.0, stop, stop_v);
  for (std::size_t j = 0; j < n; ++j) {
    EXPECT_NEAR(stop[j], stride[j], 1e-12) << joints_[j].name;
    EXPECT_NEAR(stop_v[j], stride_v[j], 1e-9) << joints_[j].name;
  }
  // 0.63 s of the closing step, its double support of 0.14 s, the stand of 1.5 s.
  EXPECT_NEAR(gait_.lead_out_s(), 2.27, 0.011);
  gait_.sample_lead_out(gait_.lead_out_s(), end, end_v);
  EXPECT_EQ(end, gait_.rest_posture()) << "the stop ends where the lead-in starts";
  // Still but for the last sample's IK against the lead-in's posture (0.009 rad/s at most): the
  // hold's zero velocity is no step to speak of.
  for (std::size_t j = 0; j < n; ++j) EXPECT_LT(std::abs(end_v[j]), 0.015) << joints_[j].name;
  std::map<std::string, double> angles;
  for (std::size_t j = 0; j < n; ++j) angles[joints_[j].name] = end[j];
  const auto model = kinematics::RobotModel::from_file(kSource / "config/guroo.urdf");
  const auto left = model.pose_in_base("l_foot", angles).translation;
  const auto right = model.pose_in_base("r_foot", angles).translation;
  EXPECT_NEAR(left.x, right.x, 1e-4);
  EXPECT_NEAR(left.y - right.y, 0.13, 1e-4);
  // The planned ZMP at the middle of both soles, the stabiliser's share faded out.
  motion::Setpoints at;
  at.lead_out = gait_.lead_out_s();
  const motion::GaitPoint point = gait_.planned(at);
  EXPECT_EQ(point.support, 0);
  EXPECT_NEAR(point.zmp_y, 0.0, 1e-3);
  EXPECT_EQ(point.stabilised, 0.0);
  at.lead_out = 0.5;  // in the closing step's single support: the stabiliser's whole shift
  EXPECT_EQ(gait_.planned(at).stabilised, 1.0);
}

// The sequencer on the gait: a stop plays the stop steps from the cycle's end without a step in
// the set-points, holds their end still, and a start from there plays the lead-in again once the
// hold has lasted restart_standing_s.
TEST_F(ProjectGait, AStopPlaysTheStopStepsAndARestartTheLeadIn) {
  const std::size_t n = joints_.size();
  std::vector<std::unique_ptr<motion::CyclicMotion>> motions;
  motions.push_back(load_motion_file(kSource / "config/motions/gait.yaml", joints_,
                                     gait_limits(joints_), 0, kSource / "config/guroo.urdf")
                        .motion);
  const motion::CyclicMotion& gait = *motions[0];
  motion::Trajectory trajectory(std::move(motions), {"gait"}, 0, 2.0);
  motion::MotionSequencer sequencer(trajectory, n);
  const double dt = 0.02;
  const double walking = 2.0 + gait.lead_in_s();
  std::vector<double> last(n);
  double largest_step = 0;
  bool stopped_in_steps = false;
  int t = 0;
  for (; t * dt < walking + 1.5 * gait.period(); ++t)
    sequencer.advance(t * dt, motion::MotionRequest::kNone);
  sequencer.advance(t * dt, motion::MotionRequest::kStop);
  last.assign(sequencer.setpoints().position.begin(), sequencer.setpoints().position.end());
  for (++t; !sequencer.held(); ++t) {
    sequencer.advance(t * dt, motion::MotionRequest::kNone);
    const motion::Setpoints& s = sequencer.setpoints();
    stopped_in_steps = stopped_in_steps || s.lead_out >= 0;
    EXPECT_FALSE(stopped_in_steps && s.cyclic) << "nothing learns in the stop steps";
    for (std::size_t j = 0; j < n; ++j) {
      largest_step = std::max(largest_step, std::abs(s.position[j] - last[j]));
      last[j] = s.position[j];
    }
    ASSERT_LT(t * dt, walking + 2 * gait.period() + gait.lead_out_s() + 0.1) << "never held";
  }
  EXPECT_TRUE(stopped_in_steps);
  // A tick's change in the set-points within the joints' velocity limit (180 deg/s): no jump.
  EXPECT_LT(largest_step, std::numbers::pi * dt);
  const std::vector<double> rest = gait.rest_posture();
  for (std::size_t j = 0; j < n; ++j) {
    EXPECT_EQ(sequencer.setpoints().position[j], rest[j]) << joints_[j].name;
    EXPECT_EQ(sequencer.setpoints().velocity[j], 0.0) << joints_[j].name;
  }
  // A start asked at once waits until the robot has stood restart_standing_s in the hold.
  const double restart_at = (t - 1) * dt + gait.restart_standing_s();
  ASSERT_GT(gait.restart_standing_s(), 0.0);
  sequencer.advance(t * dt, motion::MotionRequest::kStart);
  while (sequencer.held()) {
    EXPECT_LT(t * dt, restart_at - 0.5 * dt) << "the start waited past the hold's standing";
    for (std::size_t j = 0; j < n; ++j) {
      EXPECT_EQ(sequencer.setpoints().position[j], rest[j]) << joints_[j].name;
    }
    sequencer.advance(++t * dt, motion::MotionRequest::kNone);
  }
  EXPECT_GT(t * dt, restart_at - 0.5 * dt) << "the start did not wait for the hold's standing";
  EXPECT_GE(sequencer.setpoints().lead_in, 0.0) << "a restart plays the lead-in";
  EXPECT_LT(sequencer.setpoints().lead_in, 1e-9);
  for (std::size_t j = 0; j < n; ++j) {
    EXPECT_EQ(sequencer.setpoints().position[j], rest[j]) << joints_[j].name;
  }
  // Stopped again, a stop cancels the waiting start: the hold goes on past its standing.
  sequencer.advance(++t * dt, motion::MotionRequest::kStop);
  while (!sequencer.held()) sequencer.advance(++t * dt, motion::MotionRequest::kNone);
  sequencer.advance(++t * dt, motion::MotionRequest::kStart);
  sequencer.advance(++t * dt, motion::MotionRequest::kStop);
  for (const int end = t + static_cast<int>(gait.restart_standing_s() / dt) + 5; t < end; ++t)
    sequencer.advance(t * dt, motion::MotionRequest::kNone);
  EXPECT_TRUE(sequencer.held()) << "the stop did not cancel the waiting start";
  sequencer.advance(t * dt, motion::MotionRequest::kStart);
  EXPECT_GE(sequencer.setpoints().lead_in, 0.0) << "after the standing a start plays at once";
}

// The project's gait with one line replaced: the error without the temporary file's name.
class RefusedGait : public ::testing::Test {
 protected:
  std::string error_with(const std::string& key, const std::string& value) {
    std::ifstream in(kSource / "config/motions/gait.yaml");
    std::string text, line;
    while (std::getline(in, line)) {
      if (line.rfind(key + ":", 0) == 0) line = key + ": " + value;
      text += line + "\n";
    }
    const auto file = std::filesystem::temp_directory_path() /
                      ("gait_file_test_" + std::to_string(::getpid()) + ".yaml");
    std::ofstream(file) << text;
    try {
      load_motion_file(file, joints_, gait_limits(joints_), 0, kSource / "config/guroo.urdf");
    } catch (const settings::ConfigError& e) {
      std::filesystem::remove(file);
      const std::string message = e.what();
      return message.substr(message.find(':') + 1);
    }
    std::filesystem::remove(file);
    return "accepted";
  }
  const std::vector<hal::JointInfo> joints_ = guroo_joints();
};

TEST_F(RefusedGait, NothingInTheProjectsGait) {
  EXPECT_EQ(error_with("step_length_m", "0.08"), "accepted");
}

TEST_F(RefusedGait, AStepLongerThanTheLegsReach) {
  const std::string error = error_with("step_length_m", "0.4");
  EXPECT_EQ(error.rfind("6:", 0), 0u) << error;  // the line of step_length_m
  EXPECT_NE(error.find("leg cannot reach its foot"), std::string::npos) << error;
}

TEST_F(RefusedGait, FeetThroughEachOther) {
  const std::string error = error_with("step_width_m", "0.09");
  EXPECT_EQ(error.rfind("7:", 0), 0u) << error;
  EXPECT_NE(error.find("pass through the stance foot"), std::string::npos) << error;
}

TEST_F(RefusedGait, AStepPeriodTheJointsCannotFollow) {
  const std::string error = error_with("step_period_s", "0.3");
  EXPECT_EQ(error.rfind("8:", 0), 0u) << error;
  EXPECT_NE(error.find("beyond the joint's limit"), std::string::npos) << error;
}

// The URDF is the config's hal.urdf: a gait file's own `model` is refused at its line.
TEST_F(RefusedGait, AModelOfItsOwn) {
  const std::string error = error_with("shape", "gait\nmodel: ../guroo.urdf");
  EXPECT_EQ(error.rfind("6:", 0), 0u) << error;
  EXPECT_NE(error.find("model: has moved to `hal.urdf`"), std::string::npos) << error;
}

TEST_F(RefusedGait, AnUnknownParameter) {
  const std::string error = error_with("lift_m", "0.03\nstride_m: 0.2");
  EXPECT_NE(error.find("stride_m"), std::string::npos) << error;
}

}  // namespace
}  // namespace jointd::config
