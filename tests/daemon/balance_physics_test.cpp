// The balance estimate against the simulated robot's physics, through the whole loop (the sim's
// load cells, the URDF's chains, the body's attitude): standing still, the centre of pressure
// lies under the centre of mass, worked out here from the URDF's masses (urdfdom) and the link
// poses KDL's tree solver gives for the measured angles; and a push shrinks the margin before the
// body tips.
#include <gtest/gtest.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <vector>

#include "assembled_sim_loop.hpp"
#include "kinematics/robot_model.hpp"

namespace jointd {
namespace {

const std::filesystem::path kSource = JOINTD_SOURCE_DIR;

std::filesystem::path write_config(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() /
                    ("jointd-balance-" + name + "-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(path) << "include: " << (kSource / "config/guroo-crouch.yaml").string() << "\n"
                      << text;
  return path;
}

struct SimRun : test::AssembledSimLoop {
  explicit SimRun(const std::filesystem::path& config) : AssembledSimLoop(config, false) {}
  // Ticks until just after the trajectory tick at `time` s: the last telemetry row is its.
  core::TelemetryRow run_to(double time) {
    core::TelemetryRow last;
    while (loop->time() <= time) {
      loop->tick();
      loop->telemetry().drain([&](const core::TelemetryRow& row) {
        last = row;
        rows.push_back(row);
        bases.push_back(tap->base_read);
        tilts.push_back(std::max(std::abs(tap->base_read.roll), std::abs(tap->base_read.pitch)));
      });
    }
    return last;
  }

  std::vector<core::TelemetryRow> rows;
  std::vector<hal::BaseState> bases;  // the body at each row
  std::vector<double> tilts;          // rad, at each row
};

// The centre of mass on the ground, in the balance estimate's frame (under the pelvis, levelled).
// `row`'s measured joint angles, the body's attitude `base`.
balance::Point centre_of_mass(const hal::Backend& backend, const core::TelemetryRow& row,
                              const hal::BaseState& base) {
  std::ifstream file(kSource / "config/guroo.urdf");
  std::ostringstream text;
  text << file.rdbuf();
  const urdf::ModelInterfaceSharedPtr urdf = urdf::parseURDF(text.str());
  const kinematics::RobotModel model = kinematics::RobotModel::from_text(text.str(), "guroo.urdf");
  std::map<std::string, double> angles;
  for (std::size_t j = 0; j < row.joint_count; ++j)
    angles[backend.joints()[j].name] = row.joints[j].measured;
  double mass = 0, x = 0, y = 0, z = 0;
  for (const auto& [name, link] : urdf->links_) {
    if (!link->inertial || name == model.world_frame()) continue;
    const urdf::Vector3 c = link->inertial->origin.position;
    double px = c.x, py = c.y, pz = c.z;
    if (name != model.base_frame()) {
      const kinematics::FrameTransform pose = model.pose_in_base(name, angles);
      const auto& q = pose.rotation;  // rotate c by q, then translate
      const double tx = 2 * (q.y * c.z - q.z * c.y), ty = 2 * (q.z * c.x - q.x * c.z),
                   tz = 2 * (q.x * c.y - q.y * c.x);
      px = c.x + q.w * tx + (q.y * tz - q.z * ty) + pose.translation.x;
      py = c.y + q.w * ty + (q.z * tx - q.x * tz) + pose.translation.y;
      pz = c.z + q.w * tz + (q.x * ty - q.y * tx) + pose.translation.z;
    }
    const double m = link->inertial->mass;
    mass += m;
    x += m * px;
    y += m * py;
    z += m * pz;
  }
  x /= mass, y /= mass, z /= mass;
  const double cr = std::cos(base.roll), sr = std::sin(base.roll);
  const double cp = std::cos(base.pitch), sp = std::sin(base.pitch);
  return {cp * x + sp * sr * y + sp * cr * z, cr * y - sr * z};
}

TEST(BalancePhysics, StandingStillTheCentreOfPressureIsUnderTheCentreOfMass) {
  SimRun run(write_config("still", "motion: {settle_s: 6}\n"));
  const core::TelemetryRow row = run.run_to(5.0);  // the rest posture reached at 6 s, slowly
  ASSERT_TRUE(row.balance_valid);
  const balance::Point com = centre_of_mass(*run.tap, row, run.bases.back());
  EXPECT_NEAR(row.cop.x, com.x, 0.003) << "CoM x " << com.x << ", CoP x " << row.cop.x;
  EXPECT_NEAR(row.cop.y, com.y, 0.003) << "CoM y " << com.y << ", CoP y " << row.cop.y;
  EXPECT_GT(row.margin, 0.03);
}

TEST(BalancePhysics, APushShrinksTheMarginBeforeTheBodyTips) {
  SimRun run(write_config("push",
                          "motion: {settle_s: 8}\nhal: {sim: {events: [{at: 3.0, type: push, "
                          "link: pelvis, force: [150.0, 0.0, 0.0], duration: 0.2}]}}\n"));
  run.run_to(6.0);
  double standing = 0;
  double first_small = -1, first_tilted = -1;
  for (std::size_t i = 0; i < run.rows.size(); ++i) {
    const core::TelemetryRow& row = run.rows[i];
    if (row.time < 3.0) {
      if (row.balance_valid) standing = row.margin;
      continue;
    }
    if (first_small < 0 && (!row.balance_valid || row.margin < 0.25 * standing))
      first_small = row.time;
    if (first_tilted < 0 && run.tilts[i] > 5 * settings::kRadiansPerDegree) first_tilted = row.time;
  }
  ASSERT_GT(standing, 0.03);
  ASSERT_GT(first_small, 0) << "the push never shrank the margin";
  ASSERT_GT(first_tilted, 0) << "the push did not tip the body";
  EXPECT_LT(first_small, first_tilted)
      << "margin small at " << first_small << " s, tilted at " << first_tilted << " s";
}

}  // namespace
}  // namespace jointd
