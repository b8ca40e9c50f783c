#include "config/gait_file.hpp"

#include <jointd/settings/read_fields.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <vector>

#include "config/daemon_config.hpp"
#include "kinematics/robot_model.hpp"
#include "motion/gait_motion.hpp"
#include "motion/gait_plan.hpp"

namespace jointd::config {

namespace {

constexpr double kGravity = 9.81;             // m/s², the plan's (the simulation's too)
constexpr double kReachTolerance = 1e-5;      // m or rad of pose error the legs' IK may leave
constexpr double kPeriodicTolerance = 1e-3;   // m of the stride's mismatch over a cycle
constexpr double kSoleClearance = 0.02;       // m between the soles' contact points
constexpr int kCentreOfMassIterations = 4;    // of placing the pelvis under the planned CoM
constexpr std::size_t kChecksPerSample = 4;   // of the joints' velocity and acceleration
constexpr double kShiftStep = 1e-3;           // m, the legs' Jacobian's finite difference
constexpr double kRestTolerance = 1e-3;       // m of the stop's CoM state off rest at its end
constexpr double kRestAngleTolerance = 1e-3;  // rad of its posture off the lead-in's first

std::string number(double value, int precision = 3) {
  std::ostringstream out;
  out.precision(precision);
  out << value;
  return out.str();
}

struct Sole {
  motion::Vec3 centre;  // relative to the ankle, on the floor (z: minus the ankle's height)
  double width = 0;     // across its contact points
};

Sole sole_of(const kinematics::RobotModel& model, const std::string& foot) {
  const std::vector<kinematics::Vector3> points = model.sole_points(foot);
  Sole sole;
  double low_y = points[0].y, high_y = points[0].y, low_x = points[0].x, high_x = points[0].x;
  sole.centre.z = points[0].z;
  for (const kinematics::Vector3& p : points) {
    low_x = std::min(low_x, p.x);
    high_x = std::max(high_x, p.x);
    low_y = std::min(low_y, p.y);
    high_y = std::max(high_y, p.y);
    sole.centre.z = std::min(sole.centre.z, p.z);
  }
  sole.centre.x = 0.5 * (low_x + high_x);
  sole.centre.y = 0.5 * (low_y + high_y);
  sole.width = high_y - low_y;
  return sole;
}

// Both legs' inverse kinematics with the pelvis placed so the whole body's centre of mass is
// where the plan puts it (iterated: the legs' own mass moves with them).
class Legs {
 public:
  Legs(const kinematics::RobotModel& model, const kinematics::JointOrder& order,
       std::unique_ptr<kinematics::LegSolver> left, std::unique_ptr<kinematics::LegSolver> right,
       double pelvis_height)
      : model_(model),
        order_(order),
        left_(std::move(left)),
        right_(std::move(right)),
        pelvis_height_(pelvis_height) {}

  struct Solved {
    double error = 0;  // the larger leg's pose error left
    bool left_worse = false;
    double pelvis_x = 0, pelvis_y = 0;
  };

  // `angles` (the HAL's order) seeded from the last solution and solved into; `offset` the CoM's
  // horizontal offset from the pelvis, carried from sample to sample.
  Solved solve(const motion::GaitSample& at, std::vector<double>& angles,
               kinematics::Vector3& offset) const {
    Solved solved;
    for (int i = 0; i < kCentreOfMassIterations; ++i) {
      solved = place(at, at.com_x - offset.x, at.com_y - offset.y, angles);
      offset = model_.centre_of_mass(order_, angles);
    }
    return solved;
  }

  // Both legs with the pelvis at (x, y).
  Solved place(const motion::GaitSample& at, double x, double y,
               std::vector<double>& angles) const {
    const auto relative = [&](const motion::Vec3& ankle) {
      return kinematics::Vector3{ankle.x - x, ankle.y - y, ankle.z - pelvis_height_};
    };
    const double left = left_->solve(relative(at.left), angles);
    const double right = right_->solve(relative(at.right), angles);
    return Solved{std::max(left, right), left >= right, x, y};
  }

  const std::vector<std::size_t>& left_joints() const { return left_->joints(); }
  const std::vector<std::size_t>& right_joints() const { return right_->joints(); }

 private:
  const kinematics::RobotModel& model_;
  const kinematics::JointOrder& order_;
  std::unique_ptr<kinematics::LegSolver> left_, right_;
  double pelvis_height_;
};

std::unique_ptr<kinematics::LegSolver> leg(const kinematics::RobotModel& model,
                                           const kinematics::JointOrder& order,
                                           const settings::ConfigReader& at,
                                           const std::string& foot) {
  try {
    return model.leg_solver(foot, order);
  } catch (const kinematics::ModelError& e) {
    at.fail(e.what());
  }
}

// Where in the plan a sample is, for an error: the lead-in's time or the stride's phase.
std::string where(const motion::GaitPlan& plan, std::size_t sample) {
  if (sample < plan.lead_in) {
    return "at " + number(static_cast<double>(sample) * plan.dt) + " s into the lead-in";
  }
  return "at phase " +
         number(static_cast<double>(sample - plan.lead_in) / static_cast<double>(plan.stride));
}

// Each moving joint's velocity and acceleration over the lead-in, the stride and the stop steps
// within its limits, sampled between the plan's samples too.
void check_limits(const motion::GaitMotion& gait, const motion::GaitPlan& plan,
                  std::span<const std::size_t> moving, std::span<const hal::JointInfo> joints,
                  std::span<const MotionLimits> limits, const settings::ConfigReader& at) {
  const std::size_t n = joints.size();
  std::vector<double> position(n), velocity(n), previous(n), acceleration(n);
  const std::size_t walk = (plan.lead_in + plan.stride) * kChecksPerSample;
  const std::size_t samples = walk + plan.stop * kChecksPerSample;
  const double step = plan.dt / static_cast<double>(kChecksPerSample);
  const double lead_in = gait.lead_in_s();
  for (std::size_t i = 0; i <= samples; ++i) {
    const bool stopping = i > walk;
    const double time = static_cast<double>(stopping ? i - walk : i) * step;
    const bool in_lead_in = !stopping && time < lead_in;
    const double phase = in_lead_in || stopping ? 0.0 : (time - lead_in) / gait.period();
    if (stopping) {
      gait.sample_lead_out(time, position, velocity);
    } else if (in_lead_in) {
      gait.sample_lead_in(time, position, velocity);
    } else {
      gait.sample(std::min(phase, 1.0 - 1e-12), position, velocity);
      gait.sample_acceleration(std::min(phase, 1.0 - 1e-12), acceleration);
    }
    const std::string place =
        stopping ? "at " + number(time) + " s into the stop" : where(plan, i / kChecksPerSample);
    for (const std::size_t j : moving) {
      if (in_lead_in || stopping)
        acceleration[j] = i == 0 ? 0.0 : (velocity[j] - previous[j]) / step;
      const auto refuse = [&](double value, double limit, const char* what, const char* unit) {
        at.fail(joints[j].name + ": the gait's " + what + " reaches " +
                number(value / settings::kRadiansPerDegree) + " " + unit + " " + place +
                ", beyond the joint's limit of " + number(limit / settings::kRadiansPerDegree) +
                " " + unit +
                " (motion.limits): a longer step_period_s, or a shorter or lower step?");
      };
      if (std::abs(velocity[j]) > limits[j].velocity) {
        refuse(velocity[j], limits[j].velocity, "velocity", "deg/s");
      }
      if (std::abs(acceleration[j]) > limits[j].acceleration) {
        refuse(acceleration[j], limits[j].acceleration, "acceleration", "deg/s²");
      }
    }
    previous = velocity;
  }
}

// `hold_integral_per_s`: the stop's hold's integral gain per joint (0 unless listed), 1/s.
std::vector<double> hold_integrals(const settings::ConfigReader& gains,
                                   std::span<const hal::JointInfo> joints) {
  std::vector<double> integral(joints.size(), 0.0);
  for (const std::string& name : gains.defined() ? gains.keys() : std::vector<std::string>{}) {
    integral[joint_index(joints, gains[name], name)] = gains[name].number(0, 100);
  }
  return integral;
}

// The sole of the left foot, the feet far enough apart for the swing foot to pass the other.
Sole checked_sole(const settings::ConfigReader& root, const kinematics::RobotModel& model,
                  const motion::GaitParameters& p) {
  const Sole sole = [&] {
    try {
      return sole_of(model, p.left_foot);
    } catch (const kinematics::ModelError& e) {
      root["left_foot"].fail(e.what());
    }
  }();
  if (p.step_width - sole.width < kSoleClearance) {
    root["step_width_m"].fail("the feet's soles are " + number(sole.width) +
                              " m wide across their contact points: " + number(p.step_width) +
                              " m between the feet's centre lines leaves less than " +
                              number(kSoleClearance) +
                              " m between them, the swing foot would pass through the stance "
                              "foot");
  }
  return sole;
}

// Every joint's angle at each of `samples` (the legs' by their IK, from `seed`), the ZMP against
// the pelvis, and the legs' Jacobian against the pelvis's place; `where` names a sample in an
// error.
motion::GaitTables solve_plan(const settings::ConfigReader& root,
                              std::span<const motion::GaitSample> samples,
                              const std::function<std::string(std::size_t)>& where,
                              const Legs& legs, std::span<const std::size_t> moving,
                              std::span<const hal::JointInfo> joints, std::vector<double>& seed,
                              kinematics::Vector3& offset) {
  const std::size_t n = joints.size();
  const std::size_t count = samples.size();
  motion::GaitTables solved_plan{
      std::vector<std::vector<double>>(n, std::vector<double>(count)),
      std::vector<std::vector<double>>(n, std::vector<double>(count, 0.0)),
      {},
      std::vector<motion::GaitPoint>(count)};
  solved_plan.shift_y = solved_plan.shift_x;
  for (std::size_t i = 0; i < count; ++i) {
    const motion::GaitSample& at = samples[i];
    const Legs::Solved solved = legs.solve(at, seed, offset);
    if (solved.error > kReachTolerance) {
      root["step_length_m"].fail(std::string("the ") + (solved.left_worse ? "left" : "right") +
                                 " leg cannot reach its foot " + where(i) + " (" +
                                 number(solved.error * 1000) +
                                 " mm off): a shorter step, or a lower pelvis_height_m?");
    }
    for (const std::size_t j : moving) {
      if (seed[j] >= joints[j].position_min && seed[j] <= joints[j].position_max) continue;
      root["step_length_m"].fail(
          joints[j].name + ": the gait needs " + number(seed[j] / settings::kRadiansPerDegree) +
          " deg " + where(i) + ", outside its range [" +
          number(joints[j].position_min / settings::kRadiansPerDegree) + ", " +
          number(joints[j].position_max / settings::kRadiansPerDegree) +
          "] deg (hal.joints[].range): a shorter step, or another pelvis_height_m?");
    }
    for (std::size_t j = 0; j < n; ++j) solved_plan.tracks[j][i] = seed[j];
    // The legs' Jacobian against the pelvis's place, by finite differences of the IK.
    for (const bool forward : {true, false}) {
      std::vector<double> shifted = seed;
      legs.place(at, solved.pelvis_x + (forward ? kShiftStep : 0.0),
                 solved.pelvis_y + (forward ? 0.0 : kShiftStep), shifted);
      for (const std::size_t j : moving) {
        (forward ? solved_plan.shift_x : solved_plan.shift_y)[j][i] =
            (shifted[j] - seed[j]) / kShiftStep;
      }
    }
    // The model's centre of mass for these angles (offset, from the pelvis) against each ankle.
    const double com_x = solved.pelvis_x + offset.x, com_y = solved.pelvis_y + offset.y;
    solved_plan.points[i] = {at.zmp_x - solved.pelvis_x,
                             at.zmp_y - solved.pelvis_y,
                             at.support,
                             static_cast<double>(at.step),
                             at.stabilised,
                             com_x - at.left.x,
                             com_y - at.left.y,
                             com_x - at.right.x,
                             com_y - at.right.y};
  }
  return solved_plan;
}

// The stop steps' tables, solved from the stride's first posture: they start there exactly and
// end in the lead-in's first posture, refused at `stop_standing_s` when the plan or the legs are
// not at rest there yet.
motion::GaitTables solve_stop(const settings::ConfigReader& root, const motion::GaitPlan& plan,
                              const motion::GaitTables& walk, const Legs& legs,
                              std::span<const std::size_t> moving,
                              std::span<const hal::JointInfo> joints,
                              const kinematics::RobotModel& model,
                              const kinematics::JointOrder& order) {
  if (plan.stop_rest_error > kRestTolerance) {
    root["stop_standing_s"].fail(
        "the stop's centre of mass is " + number(plan.stop_rest_error * 1000) +
        " mm from rest over the feet's middle at its end: a longer stand?");
  }
  std::vector<double> seed(joints.size());
  for (std::size_t j = 0; j < joints.size(); ++j) seed[j] = walk.tracks[j][plan.lead_in];
  kinematics::Vector3 offset = model.centre_of_mass(order, seed);
  const auto where = [&](std::size_t i) {
    return "at " + number(static_cast<double>(i) * plan.dt) + " s into the stop";
  };
  motion::GaitTables stop =
      solve_plan(root, plan.stop_samples, where, legs, moving, joints, seed, offset);
  for (std::size_t j = 0; j < joints.size(); ++j) {
    std::vector<double>& track = stop.tracks[j];
    const double rest = walk.tracks[j][0];
    if (std::abs(track[plan.stop] - rest) > kRestAngleTolerance) {
      root["stop_standing_s"].fail(joints[j].name + ": the stop ends " +
                                   number((track[plan.stop] - rest) / settings::kRadiansPerDegree) +
                                   " deg off the standing posture: a longer stand?");
    }
    track.front() = walk.tracks[j][plan.lead_in];
    std::fill(track.end() - 2, track.end(), rest);
  }
  return stop;
}

// The gait's plan, refused at the key to change when it has not settled into a periodic stride.
motion::GaitPlan periodic_plan(const settings::ConfigReader& root, const motion::GaitParameters& p,
                               double com_height, const Sole& sole, double ankle_height) {
  motion::GaitPlan plan = [&] {
    try {
      return motion::plan_gait(p, com_height, kGravity, sole.centre, ankle_height);
    } catch (const std::exception& e) {
      root["preview_s"].fail(e.what());
    }
  }();
  if (plan.periodicity_error > kPeriodicTolerance) {
    root["start_strides"].fail(
        "the plan has not settled into a periodic stride by then: its "
        "centre of mass is " +
        number(plan.periodicity_error * 1000) + " mm off after one stride; more start strides?");
  }

  return plan;
}

}  // namespace

std::unique_ptr<motion::CyclicMotion> load_gait(const settings::ConfigReader& root,
                                                std::span<const hal::JointInfo> joints,
                                                std::span<const MotionLimits> limits,
                                                double period_s,
                                                const std::filesystem::path& robot_urdf,
                                                const std::function<void(double)>& fingerprint) {
  motion::GaitParameters p;
  root.refuse_moved("model", "hal.urdf",
                    "the config names the robot's URDF once, for the gait's legs too");
  settings::read_fields(root, p, kGaitExtraKeys);
  if (period_s > 0) p.step_period = period_s / 2;
  if (robot_urdf.empty()) {
    root["shape"].fail(
        "a gait's legs are solved on the robot's URDF, and the config names none (hal.urdf)");
  }
  std::vector<std::string> names;
  for (const hal::JointInfo& joint : joints) names.push_back(joint.name);

  const auto model = [&] {
    try {
      return kinematics::RobotModel::from_file(robot_urdf);
    } catch (const kinematics::ModelError& e) {
      root["shape"].fail(std::string(e.what()) + " (hal.urdf)");
    }
  }();
  const kinematics::JointOrder order = model.order(names);
  const Legs legs(model, order, leg(model, order, root["left_foot"], p.left_foot),
                  leg(model, order, root["right_foot"], p.right_foot), p.pelvis_height);
  std::vector<std::size_t> moving = legs.left_joints();
  moving.insert(moving.end(), legs.right_joints().begin(), legs.right_joints().end());

  std::vector<double> angles =
      held_angles(root["hold_deg"], moving, joints, "is a leg's: the gait moves it");
  const Sole sole = checked_sole(root, model, p);

  // The standing posture gives the centre of mass's height for the pendulum.
  const double ankle_height = -sole.centre.z;
  motion::GaitSample standing;
  standing.left = {0, 0.5 * p.step_width, ankle_height};
  standing.right = {0, -0.5 * p.step_width, ankle_height};
  kinematics::Vector3 offset = model.centre_of_mass(order, angles);
  // The legs' first seed mid-range: a bent knee, not the straight leg's singularity.
  for (const std::size_t j : moving)
    angles[j] = 0.5 * (joints[j].position_min + joints[j].position_max);
  std::vector<double> seed = angles;
  if (legs.solve(standing, seed, offset).error > kReachTolerance) {
    root["pelvis_height_m"].fail("the legs cannot stand with the pelvis " +
                                 number(p.pelvis_height) + " m above the floor");
  }
  const double com_height = p.pelvis_height + offset.z;

  const motion::GaitPlan plan = periodic_plan(root, p, com_height, sole, ankle_height);
  const auto walk_where = [&](std::size_t i) { return where(plan, i); };
  motion::GaitTables walk =
      solve_plan(root, plan.samples, walk_where, legs, moving, joints, seed, offset);
  walk.pendulum_frequency = std::sqrt(kGravity / com_height);
  const motion::GaitTables stop = solve_stop(root, plan, walk, legs, moving, joints, model, order);
  auto gait = std::make_unique<motion::GaitMotion>(
      walk, stop, plan.lead_in, plan.stride, plan.stop, plan.dt,
      motion::GaitRestart{hold_integrals(root["hold_integral_per_s"], joints), p.restart_standing});
  check_limits(*gait, plan, moving, joints, limits, root["step_period_s"]);
  fingerprint(gait->period());
  for (const std::vector<double>& track : walk.tracks)
    for (const double value : track) fingerprint(value);
  return gait;
}

}  // namespace jointd::config
