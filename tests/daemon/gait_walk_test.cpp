// GuRoo walks (config/guroo-gait.yaml: the project's gait, PI only, the stabiliser on), in
// lockstep through the whole loop on Simbody and on MuJoCo (config/hal/mujoco.yaml); on MuJoCo on a
// floor of friction 0.3, since at the config's 0.9 its feet grip at touch-down where Simbody's
// slide and the robot falls in the third stride (docs/results.md, section 13): 40 steps of the
// steady stride after the lead-in's 4, without a fall; the pelvis goes forward by at least 0.08 m a
// step; the measured ZMP (the feet's load cells) stays within a bound of the planned in single
// support. A lateral push at the pelvis in mid-stance: survived with the stabiliser on.
// The run report's walk (the distance, the steps, the ZMP error from the loop's cycle records)
// agrees with what the test measures itself from the backend's base pose and the telemetry. A
// stop stands still; a restart from its hold walks on. The stabiliser's opt-in DCM term walks too.
#include <gtest/gtest.h>

#include <jointd/hal/joint_map.hpp>
#include <jointd/settings/document.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <ostream>
#include <string>
#include <vector>

#include "app/daemon_app.hpp"
#include "app/run_report.hpp"
#include "assembled_sim_loop.hpp"
#include "config/motion_file.hpp"
#include "kinematics/robot_model.hpp"
#include "motion/gait_motion.hpp"

namespace jointd {
namespace {

const std::filesystem::path kSource = JOINTD_SOURCE_DIR;
constexpr double kSettle = 2.0;       // s, config/guroo-crouch.yaml's settle_s
constexpr int kStrides = 20;          // 40 steps
constexpr double kStepLength = 0.08;  // m, config/motions/gait.yaml

// An engine the walk runs on, and the floor it walks on there (a `hal.sim` fragment).
struct Engine {
  std::string name;
  bool mujoco;
  std::string floor;
};
void PrintTo(const Engine& engine, std::ostream* out) {
  *out << engine.name;
}

// The gait's config on `engine` (Simbody's as it is, or switched to MuJoCo by its include), with
// `sim` more of its `hal.sim` section and `stabiliser` of `balance.stabiliser`.
std::filesystem::path write_config(const Engine& engine, const std::string& name,
                                   const std::string& sim, const std::string& stabiliser) {
  const auto path =
      std::filesystem::temp_directory_path() /
      ("jointd-gait-" + engine.name + "-" + name + "-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream out(path);
  out << "include: [" << (kSource / "config/guroo-gait.yaml").string();
  if (engine.mujoco) out << ", " << (kSource / "config/hal/mujoco.yaml").string();
  out << "]\nhal: {sim: {" << engine.floor << (engine.floor.empty() || sim.empty() ? "" : ", ")
      << sim << "}}\n";
  if (!stabiliser.empty()) out << "balance: {stabiliser: {" << stabiliser << "}}\n";
  return path;
}

struct Walk : test::AssembledSimLoop {
  Walk(const Engine& engine, const std::string& name, const std::string& sim = "",
       const std::string& stabiliser = "")
      : AssembledSimLoop(write_config(engine, name, sim, stabiliser), true) {
    const auto document = settings::Document::load(kSource / "config/hal/guroo.yaml");
    const auto joints = hal::parse_hal_config(document->section("hal")).joints;
    std::vector<config::MotionLimits> limits(joints.size());
    for (std::size_t j = 0; j < joints.size(); ++j) {
      if (joints[j].name.find("knee") != std::string::npos)
        limits[j].acceleration = 3600 * settings::kRadiansPerDegree;
    }
    plan = config::load_motion_file(kSource / "config/motions/gait.yaml", joints, limits, 0,
                                    kSource / "config/guroo.urdf")
               .motion;
    report = std::make_unique<app::RunReport>(loop->joints(), 5);
  }
  const motion::GaitMotion& gait() const { return dynamic_cast<const motion::GaitMotion&>(*plan); }
  double walking_from() const { return kSettle + gait().lead_in_s(); }

  // Ticks to `time` s; records the body and the ZMP error in the steady strides' single supports.
  void run_to(double time) {
    while (loop->time() <= time) {
      loop->tick();
      loop->telemetry().drain([&](const core::TelemetryRow& row) {
        const hal::BaseState& base = tap->base_read;
        tilt = std::max(tilt, std::max(std::abs(base.roll), std::abs(base.pitch)));
        lowest = std::min(lowest, base.height);
        if (row.time <= walking_from()) {
          start_x = base.x;
          return;
        }
        end_x = base.x;
        const motion::GaitPoint planned = gait().planned(row.phase);
        if (planned.support == 0 || !row.balance_valid) return;
        const double ex = row.cop.x - planned.zmp_x, ey = row.cop.y - planned.zmp_y;
        error_sq += ex * ex + ey * ey;
        ++error_samples;
      });
      core::CycleRecord record;
      while (loop->cycles().try_pop(record)) {
        report->add(record);
        cycles_end_x = end_x;  // the base the cycle closed with
        closed_error_sq = error_sq;
        closed_error_samples = error_samples;
        closed_saturated_ticks = loop->stabiliser_counters().saturated_ticks;
      }
    }
  }
  double zmp_rms() const { return std::sqrt(error_sq / static_cast<double>(error_samples)); }
  // Over the closed cycles only.
  double closed_zmp_rms() const {
    return std::sqrt(closed_error_sq / static_cast<double>(closed_error_samples));
  }

  std::unique_ptr<motion::CyclicMotion> plan;
  std::unique_ptr<app::RunReport> report;
  double tilt = 0, lowest = 1e9, start_x = 0, end_x = 0, error_sq = 0;
  std::size_t error_samples = 0;
  double cycles_end_x = 0, closed_error_sq = 0;  // as of the last closed cycle
  std::size_t closed_error_samples = 0;
  std::uint64_t closed_saturated_ticks = 0;
};

class GaitWalk : public ::testing::TestWithParam<Engine> {};

TEST_P(GaitWalk, FortyStepsForwardWithoutAFall) {
  Walk walk(GetParam(), "forty");
  walk.run_to(walk.walking_from() + kStrides * walk.gait().period());
  EXPECT_LT(walk.tilt, 15 * settings::kRadiansPerDegree) << "the body tilted: a fall";
  EXPECT_GT(walk.lowest, 0.6) << "the pelvis came down: a fall";
  // At least the plan's 0.08 m a step (the feet slide forward at touch-down: 4.40 m measured on
  // Simbody, 4.14 m on MuJoCo, of the plan's 3.2 m), and not a slide of the whole body.
  const double planned = 2 * kStrides * kStepLength;
  EXPECT_GT(walk.end_x - walk.start_x, 0.9 * planned)
      << "walked " << walk.end_x - walk.start_x << " m of " << planned;
  EXPECT_LT(walk.end_x - walk.start_x, 1.6 * planned)
      << "walked " << walk.end_x - walk.start_x << " m of " << planned;
  // The stance foot rolls onto an edge every step and the stabiliser pulls the body back: the
  // measured ZMP is 49 mm (Simbody) and 41 mm (MuJoCo) RMS off the plan's in single support.
  EXPECT_LT(walk.zmp_rms(), 0.06) << "ZMP error RMS " << walk.zmp_rms() << " m";
  // The report's walk over its closed cycles against the test's own figures over the same span.
  const std::optional<app::GaitSummary> reported = walk.report->gait();
  ASSERT_TRUE(reported.has_value()) << "the report has no walk";
  EXPECT_GE(walk.report->cycles(), static_cast<std::size_t>(kStrides - 1));
  EXPECT_EQ(reported->steps, 2 * walk.report->cycles()) << "two steps a stride";
  const double measured = walk.cycles_end_x - walk.start_x;
  EXPECT_NEAR(reported->distance, measured, 0.02 * measured)
      << "the report walked " << reported->distance << " m, the base pose says " << measured;
  EXPECT_NEAR(reported->zmp_error, walk.closed_zmp_rms(), 0.05 * walk.closed_zmp_rms());
  const std::optional<app::BalanceSummary> balance = walk.report->balance();
  ASSERT_TRUE(balance.has_value());
  // The stance foot rolls onto its edge in single support too: both are about 0 mm on this walk.
  EXPECT_GE(balance->stance_min_margin, balance->min_margin);
  // The stabiliser's saturation as supervisor events, at most one a cycle, their counts the
  // saturated ticks (those of the closing tick itself are the next event's).
  std::size_t events = 0;
  std::uint64_t told = 0;
  core::SupervisorEvent event;
  while (walk.loop->supervisor().events().try_pop(event)) {
    if (event.kind != core::SupervisorEventKind::kStabiliserSaturated) continue;
    ++events;
    told += event.count;
    EXPECT_GT(event.value, event.reference) << "a saturated shift asks for more than the limit";
    EXPECT_DOUBLE_EQ(event.reference, 0.03);
  }
  EXPECT_GT(events, 0u) << "the walk saturates the stabiliser";
  EXPECT_LE(events, walk.report->cycles());
  EXPECT_LE(told, walk.closed_saturated_ticks);
  EXPECT_GE(told + 1, walk.closed_saturated_ticks);
  std::printf("stabiliser: %zu saturation events for %llu saturated ticks\n", events,
              static_cast<unsigned long long>(told));
  std::printf(
      "report: walked %.3f m (base pose %.3f m) in %llu steps over %zu cycles; ZMP error %.1f mm "
      "(test %.1f mm); smallest margin %.1f mm, in stance %.1f mm\n",
      reported->distance, measured, static_cast<unsigned long long>(reported->steps),
      walk.report->cycles(), reported->zmp_error * 1000, walk.closed_zmp_rms() * 1000,
      balance->min_margin * 1000, balance->stance_min_margin * 1000);
  std::printf(
      "walked %.3f m in %d steps; ZMP error RMS %.1f mm in single support; largest tilt "
      "%.1f deg\n",
      walk.end_x - walk.start_x, 2 * kStrides, walk.zmp_rms() * 1000,
      walk.tilt / settings::kRadiansPerDegree);
}

// The stabiliser's DCM term (config/experiments/gait-dcm.yaml's gains: opt-in) walks the 40 steps
// on Simbody too, its shift held at its limit in a few ticks where the ZMP term alone saturates in
// dozens (66 in the 40 steps), the feet sliding less. On MuJoCo (friction 0.3) it falls within
// them: one reason it stays opt-in (docs/results.md, 13).
TEST(GaitWalkSimbody, TheDcmTermWalksFortyStepsAndSeldomSaturates) {
  Walk walk(Engine{"simbody", false, ""}, "dcm", "",
            "dcm_gain: 4, velocity_cutoff_hz: 2, max_shift_mm: 50");
  walk.run_to(walk.walking_from() + kStrides * walk.gait().period());
  EXPECT_LT(walk.tilt, 15 * settings::kRadiansPerDegree) << "the body tilted: a fall";
  EXPECT_GT(walk.lowest, 0.6) << "the pelvis came down: a fall";
  const double planned = 2 * kStrides * kStepLength;
  EXPECT_GT(walk.end_x - walk.start_x, 0.9 * planned);
  EXPECT_LT(walk.end_x - walk.start_x, 1.5 * planned);
  EXPECT_LT(walk.zmp_rms(), 0.06) << "ZMP error RMS " << walk.zmp_rms() << " m";
  const core::StabiliserCounters counters = walk.loop->stabiliser_counters();
  EXPECT_GT(counters.dcm_ticks, 0.9 * counters.corrected_ticks) << "the DCM term acted";
  EXPECT_LT(counters.saturated_ticks, 20u);
  std::printf(
      "DCM term: walked %.3f m in %d steps; ZMP error RMS %.1f mm; largest tilt %.1f deg; "
      "saturated %llu of %llu ticks\n",
      walk.end_x - walk.start_x, 2 * kStrides, walk.zmp_rms() * 1000,
      walk.tilt / settings::kRadiansPerDegree,
      static_cast<unsigned long long>(counters.saturated_ticks),
      static_cast<unsigned long long>(counters.corrected_ticks));
}

// 30 N sideways for 0.1 s at the pelvis, in the middle of the right foot's single support (phase
// 0.25) of the fifth stride: the walk goes on.
TEST_P(GaitWalk, SurvivesALateralPushInMidStance) {
  const double push_at = kSettle + 3.87 + 5 * 1.4 + 0.25 * 1.4;
  Walk walk(GetParam(), "push",
            "events: [{at: " + std::to_string(push_at) +
                ", type: push, link: pelvis, force: [0.0, 30.0, 0.0], duration: 0.1}]");
  ASSERT_NEAR(walk.walking_from(), kSettle + 3.87, 1e-6);  // the push lands where it is meant to
  walk.run_to(push_at + 5 * walk.gait().period());
  EXPECT_LT(walk.tilt, 15 * settings::kRadiansPerDegree) << "the body tilted: a fall";
  EXPECT_GT(walk.lowest, 0.6) << "the pelvis came down: a fall";
  std::printf("pushed: largest tilt %.1f deg, lowest pelvis %.3f m\n",
              walk.tilt / settings::kRadiansPerDegree, walk.lowest);
}

// A vector of the pelvis frame levelled by the body's attitude (R = Ry(pitch) Rx(roll)).
kinematics::Vector3 levelled(const kinematics::Vector3& v, const hal::BaseState& base) {
  const double cr = std::cos(base.roll), sr = std::sin(base.roll);
  const double cp = std::cos(base.pitch), sp = std::sin(base.pitch);
  const double y = cr * v.y - sr * v.z, z = sr * v.y + cr * v.z;
  return {cp * v.x + sp * z, y, -sp * v.x + cp * z};
}

// The z axis of a frame rotated by `q`.
kinematics::Vector3 z_axis(const kinematics::Quaternion& q) {
  return {2 * (q.x * q.z + q.w * q.y), 2 * (q.y * q.z - q.w * q.x),
          1 - 2 * (q.x * q.x + q.y * q.y)};
}

// Walk four strides, stop (motion.stop): the stop steps bring the trailing foot beside the
// leading one and the body to rest over both, the hold the ankles to their set-points; measured
// from the backend's load cells and body, and the measured joint angles through the URDF (not the
// plan's angles).
TEST_P(GaitWalk, StopsWithTheFeetSideBySideAndStandsStill) {
  Walk walk(GetParam(), "stop");
  const double stop_asked = walk.walking_from() + 3.5 * walk.gait().period();
  walk.run_to(stop_asked);
  walk.loop->request_motion(false);
  const double held_from =
      walk.walking_from() + 4 * walk.gait().period() + walk.gait().lead_out_s();
  const auto model = kinematics::RobotModel::from_file(kSource / "config/guroo.urdf");
  std::vector<std::string> names;
  for (const hal::JointInfo& joint : walk.assembly.backend->joints()) names.push_back(joint.name);
  const kinematics::JointOrder order = model.order(names);
  // Over the window: the worst of each figure.
  double separation = 0, tilt = 0, com_off = 0, cop_off = 0, margin = 1e9, speed = 0,
         lightest = 1e9;
  std::vector<double> previous(names.size());
  double previous_time = -1;
  bool walking_rows = false;
  // The hold's first 2 s bring the ankles to their set-points (hold_integral_per_s), the body
  // rocks on them a little longer: the fourth second.
  const double window = walk.gait().restart_standing_s() + 2.0;
  while (walk.loop->time() <= held_from + window + 1.0) {
    walk.loop->tick();
    walk.loop->telemetry().drain([&](const core::TelemetryRow& row) {
      const hal::BaseState& base = walk.tap->base_read;
      walk.tilt = std::max(walk.tilt, std::max(std::abs(base.roll), std::abs(base.pitch)));
      walk.lowest = std::min(walk.lowest, base.height);
      std::vector<double> angles(names.size());
      std::map<std::string, double> by_name;
      for (std::size_t j = 0; j < names.size(); ++j) {
        angles[j] = row.joints[j].measured;
        by_name[names[j]] = angles[j];
      }
      if (row.time >= held_from + window) {
        walking_rows = walking_rows || row.walking;
        const auto left = model.pose_in_base("l_foot", by_name);
        const auto right = model.pose_in_base("r_foot", by_name);
        separation = std::max(separation, std::abs(levelled(left.translation, base).x -
                                                   levelled(right.translation, base).x));
        for (const auto& foot : {left, right}) {
          tilt = std::max(tilt, std::acos(std::min(1.0, levelled(z_axis(foot.rotation), base).z)));
        }
        for (std::size_t f = 0; f < row.foot_count; ++f) {
          const hal::FootInfo& info = walk.assembly.backend->feet()[f];
          for (std::size_t c = 0; c < info.cells; ++c)
            lightest = std::min(lightest, row.feet[f].force[c]);
        }
        ASSERT_TRUE(row.balance_valid);
        double low_x = 1e9, high_x = -1e9, low_y = 1e9, high_y = -1e9;
        for (std::size_t v = 0; v < row.support_count; ++v) {
          low_x = std::min(low_x, row.support[v].x);
          high_x = std::max(high_x, row.support[v].x);
          low_y = std::min(low_y, row.support[v].y);
          high_y = std::max(high_y, row.support[v].y);
        }
        const double centre_x = 0.5 * (low_x + high_x), centre_y = 0.5 * (low_y + high_y);
        const kinematics::Vector3 com = levelled(model.centre_of_mass(order, angles), base);
        com_off = std::max(com_off, std::hypot(com.x - centre_x, com.y - centre_y));
        cop_off = std::max(cop_off, std::hypot(row.cop.x - centre_x, row.cop.y - centre_y));
        margin = std::min(margin, row.margin);
        // The joints' drift over the second (a row's difference is the encoders' quantum).
        if (previous_time < 0) {
          previous = angles;
          previous_time = row.time;
        } else {
          for (std::size_t j = 0; j < names.size(); ++j) {
            speed = std::max(speed, std::abs(angles[j] - previous[j]) / (row.time - previous_time));
          }
        }
      }
    });
  }
  EXPECT_FALSE(walk.loop->motion_running());
  EXPECT_FALSE(walking_rows) << "the held stand is not a walk: no plan, no stabiliser";
  EXPECT_LT(walk.tilt, 15 * settings::kRadiansPerDegree) << "the body tilted: a fall";
  EXPECT_GT(walk.lowest, 0.6) << "the pelvis came down: a fall";
  EXPECT_LT(separation, 0.01) << "the feet are " << separation << " m apart along x";
  EXPECT_LT(tilt, 2 * settings::kRadiansPerDegree) << "a foot tilts " << tilt << " rad";
  EXPECT_GT(lightest, 1.0) << "a load cell of a foot carries " << lightest << " N: not flat";
  // Measured: CoM 0.9 mm, CoP 1.0 mm off the centre on Simbody, 0.3 and 0.5 mm on MuJoCo
  // (without the hold's integral 16.0 / 20.7 mm and 10.8 / 11.6 mm, the body leaning back
  // 1.3 deg on Simbody); the joints still to the encoders' quantum.
  EXPECT_LT(com_off, 0.025) << "the CoM is " << com_off << " m off the support polygon's centre";
  EXPECT_LT(cop_off, 0.025) << "the CoP is " << cop_off << " m off the support polygon's centre";
  EXPECT_GT(margin, 0.04) << "the stance margin is " << margin << " m";
  EXPECT_LT(speed, 0.03) << "a joint moves at " << speed << " rad/s";
  std::printf(
      "stopped: feet %.1f mm apart along x, tilted %.2f deg at most, lightest cell %.1f N; CoM "
      "%.1f mm, CoP %.1f mm off the support polygon's centre; margin %.1f mm; fastest joint "
      "%.4f rad/s; largest body tilt %.1f deg\n",
      separation * 1000, tilt / settings::kRadiansPerDegree, lightest, com_off * 1000,
      cop_off * 1000, margin * 1000, speed, walk.tilt / settings::kRadiansPerDegree);
}

// Walk four strides, stop, start again (motion.start) 1 s into the stop's hold: the start waits
// until the hold has lasted restart_standing_s (2 s), in which its integral brings the ankles to
// their set-points; then the lead-in plays from the hold, the correction fading, and the robot
// walks four more strides forward without a fall.
TEST_P(GaitWalk, RestartsFromItsStopAndWalksOn) {
  Walk walk(GetParam(), "restart");
  const double period = walk.gait().period();
  walk.run_to(walk.walking_from() + 3.5 * period);
  walk.loop->request_motion(false);
  const double held_from = walk.walking_from() + 4 * period + walk.gait().lead_out_s();
  walk.run_to(held_from + 1.0);
  EXPECT_FALSE(walk.loop->motion_running());
  const double asked = walk.loop->time();
  walk.loop->request_motion(true);
  const double restarted = std::max(asked, held_from + walk.gait().restart_standing_s());
  const double walking_again = restarted + walk.gait().lead_in_s();
  std::size_t ankle_l = 0, ankle_r = 0;
  for (std::size_t j = 0; j < walk.assembly.backend->joints().size(); ++j) {
    if (walk.assembly.backend->joints()[j].name == "l_ankle_pitch") ankle_l = j;
    if (walk.assembly.backend->joints()[j].name == "r_ankle_pitch") ankle_r = j;
  }
  const std::vector<double> rest = walk.gait().rest_posture();
  double again_x = 0, end_x = 0, pitch_at_restart = 0;
  std::size_t early_rows = 0;
  double ankle_l_err = 0, ankle_r_err = 0, correction_l = 0, correction_r = 0;
  while (walk.loop->time() <= walking_again + 4 * period) {
    walk.loop->tick();
    walk.loop->telemetry().drain([&](const core::TelemetryRow& row) {
      const hal::BaseState& base = walk.tap->base_read;
      walk.tilt = std::max(walk.tilt, std::max(std::abs(base.roll), std::abs(base.pitch)));
      walk.lowest = std::min(walk.lowest, base.height);
      if (row.walking && row.time < restarted - 0.03) ++early_rows;
      if (row.time <= restarted) {
        pitch_at_restart = base.pitch;
        // The measured ankles against the plan's held set-points, and the hold's correction.
        ankle_l_err = rest[ankle_l] - row.joints[ankle_l].measured;
        ankle_r_err = rest[ankle_r] - row.joints[ankle_r].measured;
        correction_l = row.joints[ankle_l].desired - rest[ankle_l];
        correction_r = row.joints[ankle_r].desired - rest[ankle_r];
      }
      if (row.time <= walking_again) again_x = base.x;
      end_x = base.x;
    });
  }
  EXPECT_EQ(early_rows, 0u) << "the lead-in began before the hold's standing";
  // Without the hold's integral they stand 1.5 / 1.1 deg short (Simbody) and the body leans back
  // 1.3 deg; with it -0.02 / 0.08 deg, corrected by 1.5 / 0.8 deg, the body level.
  EXPECT_LT(std::abs(ankle_l_err), 0.3 * settings::kRadiansPerDegree) << "the left ankle";
  EXPECT_LT(std::abs(ankle_r_err), 0.3 * settings::kRadiansPerDegree) << "the right ankle";
  EXPECT_LT(walk.tilt, 15 * settings::kRadiansPerDegree) << "the body tilted: a fall";
  EXPECT_GT(walk.lowest, 0.6) << "the pelvis came down: a fall";
  const double planned = 2 * 4 * kStepLength;
  EXPECT_GT(end_x - again_x, 0.9 * planned) << "walked " << end_x - again_x << " m of " << planned;
  EXPECT_LT(end_x - again_x, 1.6 * planned) << "walked " << end_x - again_x << " m of " << planned;
  std::printf(
      "restarted: walked %.3f m in 8 steps after the lead-in; largest tilt %.1f deg; at the "
      "restart the body's pitch %.2f deg, the ankles %.2f / %.2f deg short of the plan's "
      "set-points, corrected by %.2f / %.2f deg\n",
      end_x - again_x, walk.tilt / settings::kRadiansPerDegree,
      pitch_at_restart / settings::kRadiansPerDegree, ankle_l_err / settings::kRadiansPerDegree,
      ankle_r_err / settings::kRadiansPerDegree, correction_l / settings::kRadiansPerDegree,
      correction_r / settings::kRadiansPerDegree);
}

INSTANTIATE_TEST_SUITE_P(
    Engines, GaitWalk,
    ::testing::Values(Engine{"simbody", false, ""},
                      Engine{"mujoco_friction03", true,
                             "contact: {static_friction: 0.3, dynamic_friction: 0.3}"}),
    [](const auto& info) { return info.param.name; });

}  // namespace
}  // namespace jointd
