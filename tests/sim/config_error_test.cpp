// Acceptance: a bad model or config is refused with a message naming the file and the element.
#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include <jointd/sim/mujoco_backend.hpp>

#include "sim_rig.hpp"

namespace jointd::sim::test {
namespace {

using ::testing::HasSubstr;

const std::string kUrdf = JOINTD_SOURCE_DIR "/config/guroo.urdf";

std::string error_of(const std::function<void(YAML::Node& hal)>& edit) {
  try {
    SimRig rig(edit);
  } catch (const settings::ConfigError& e) {
    return e.what();
  }
  return "no error";
}

// The shipped model with one text replaced, in the temp folder (never the working directory: tests
// may run from the source tree) while the object lives.
class BrokenModel {
 public:
  BrokenModel(const std::string& name, const std::string& from, const std::string& to)
      : path_(std::filesystem::temp_directory_path() /
              ("jointd-" + std::to_string(::getpid()) + "-" + name)) {
    std::ifstream in(kUrdf);
    std::stringstream text;
    text << in.rdbuf();
    std::string urdf = text.str();
    const auto at = urdf.find(from);
    if (at == std::string::npos) throw std::logic_error("no '" + from + "' in the model");
    urdf.replace(at, from.size(), to);
    std::ofstream(path_) << urdf;
  }
  ~BrokenModel() { std::filesystem::remove(path_); }
  BrokenModel(const BrokenModel&) = delete;
  BrokenModel& operator=(const BrokenModel&) = delete;
  std::string path() const { return path_.string(); }

 private:
  std::filesystem::path path_;
};

std::string error_with_model(const std::string& file) {
  return error_of([&](YAML::Node& hal) { hal["urdf"] = file; });
}

TEST(SimConfigErrors, MissingParameterNamesFileLineAndKey) {
  const std::string error =
      error_of([](YAML::Node& hal) { hal["sim"]["motor"].remove("resistance"); });
  EXPECT_THAT(error, HasSubstr("config/hal/guroo.yaml:"));
  EXPECT_THAT(error, HasSubstr(": hal.sim.motor.resistance: missing (expected a number"));
}

// A config from before hal.urdf is told where its model went, at the line that named it.
TEST(SimConfigErrors, ModelKeyMovedToHalUrdf) {
  const std::string error =
      error_of([](YAML::Node& hal) { hal["sim"]["model"] = "../guroo.urdf"; });
  EXPECT_THAT(error, HasSubstr(": hal.sim.model: has moved to `hal.urdf` (the robot's URDF is "
                               "named once, for the simulator, the balance estimate and the live "
                               "view)"));
}

TEST(SimConfigErrors, MisspeltKeyIsRefused) {
  EXPECT_THAT(error_of([](YAML::Node& hal) { hal["sim"]["substep"] = 2; }),
              HasSubstr("hal.sim.substep: unknown key (did you mean 'substeps'?) (expected one of: "
                        "substeps, gravity"));
}

TEST(SimConfigErrors, JointMapAndModelMustAgree) {
  EXPECT_THAT(error_of([](YAML::Node& hal) { hal["joints"][3]["name"] = "l_knee"; }),
              HasSubstr("hal.joints[3].name: no revolute joint 'l_knee' in"));
  EXPECT_THAT(error_of([](YAML::Node& hal) { hal["joints"].remove(20); }),
              HasSubstr("hal.urdf: joint 'r_elbow_pitch' of the model has no entry in "
                        "hal.joints"));
  EXPECT_THAT(error_of([](YAML::Node& hal) { hal["joints"][3]["range"][1] = 2.5; }),
              HasSubstr("hal.joints[3].range: exceeds the model's limits [0.000000, 2.200000] of "
                        "joint 'l_knee_pitch'"));
}

TEST(SimConfigErrors, EventsNameRealLinks) {
  EXPECT_THAT(error_of([](YAML::Node& hal) {
                hal["sim"]["events"] = YAML::Load(
                    "[{at: 40, type: payload, mass: 5, links: [l_hand], point: [0, 0, 0]}]");
              }),
              HasSubstr("hal.sim.events[0].links[0]: no link 'l_hand' in"));
  EXPECT_THAT(error_of([](YAML::Node& hal) {
                hal["sim"]["events"] = YAML::Load("[{at: 1, type: shove}]");
              }),
              HasSubstr("hal.sim.events[0].type: expected one of payload, push, friction"));
}

TEST(SimConfigErrors, PostureNamesJointsWithinTheirRange) {
  EXPECT_THAT(error_of([](YAML::Node& hal) { hal["sim"]["initial_posture"]["l_knee_pitch"] = -1; }),
              HasSubstr("hal.sim.initial_posture.l_knee_pitch: expected a number in [0, 2.2], "
                        "found '-1'"));
}

TEST(SimModelErrors, MissingFile) {
  EXPECT_THAT(error_with_model("/nonexistent/guroo.urdf"),
              HasSubstr(": hal.urdf: cannot read the robot's URDF /nonexistent/guroo.urdf: No "
                        "such file or directory (ENOENT)"));
}

TEST(SimModelErrors, NotXmlNamesTheLine) {
  const BrokenModel file("not_xml.urdf", "<link name=\"pelvis\">", "<link name=\"pelvis\"");
  EXPECT_THAT(error_with_model(file.path()), HasSubstr("not_xml.urdf:10:5: not XML: "));
}

TEST(SimModelErrors, LinkWithoutMassNamesTheLink) {
  const BrokenModel file("massless.urdf", "<mass value=\"0.9\"/>", "<mass value=\"0\"/>");
  EXPECT_THAT(
      error_with_model(file.path()),
      HasSubstr("massless.urdf:99: link 'l_foot': needs an <inertial> with a mass above 0"));
}

TEST(SimModelErrors, UnphysicalInertiaNamesTheLink) {
  const BrokenModel file("inertia.urdf", "ixx=\"0.0287833\"", "ixx=\"0.1\"");
  EXPECT_THAT(error_with_model(file.path()),
              HasSubstr("inertia.urdf:9: link 'pelvis': inertia is not physical"));
}

TEST(SimModelErrors, UnsupportedJointNamesTheJoint) {
  const BrokenModel file("prismatic.urdf", "name=\"l_knee_pitch\" type=\"revolute\"",
                         "name=\"l_knee_pitch\" type=\"prismatic\"");
  EXPECT_THAT(error_with_model(file.path()),
              HasSubstr("prismatic.urdf:62: joint 'l_knee_pitch': type not supported"));
}

TEST(SimModelErrors, ContactGeometryMustBeSpheres) {
  const BrokenModel file("box_foot.urdf", "<sphere radius=\"0.01\"/>",
                         "<box size=\"0.1 0.1 0.1\"/>");
  EXPECT_THAT(error_with_model(file.path()),
              HasSubstr("box_foot.urdf:99: link 'l_foot': <collision> must be a sphere"));
}

TEST(SimModelErrors, AFootHasAtMostEightLoadCells) {
  const std::string sphere =
      "<collision><origin xyz=\"0.11 0.04 -0.06\"/><geometry><sphere radius=\"0.01\"/>"
      "</geometry></collision>";
  std::string nine;
  for (int k = 0; k < 6; ++k) nine += sphere;
  const BrokenModel file("many_cells.urdf", sphere, nine);
  EXPECT_THAT(error_with_model(file.path()),
              HasSubstr("hal.urdf: link 'l_foot' has 9 contact spheres: a foot has at most 8 "
                        "load cells"));
}

TEST(SimConfigErrors, FootSensorKeysAreDeclared) {
  EXPECT_THAT(error_of([](YAML::Node& hal) { hal["sim"]["foot_sensors"]["noise"] = 1; }),
              HasSubstr("hal.sim.foot_sensors.noise: unknown key (expected one of: noise_n, "
                        "offset_n, saturation_n, delay_ticks)"));
  EXPECT_THAT(
      error_of([](YAML::Node& hal) { hal["sim"]["foot_sensors"]["saturation_n"] = 0; }),
      HasSubstr("hal.sim.foot_sensors.saturation_n: expected a number in [1, 100000], found '0'"));
}

TEST(SimModelErrors, UrdfdomRefusalsKeepItsReason) {
  const BrokenModel file("orphan.urdf", "<parent link=\"l_shank\"/>", "<parent link=\"l_shin\"/>");
  EXPECT_THAT(error_with_model(file.path()), HasSubstr("orphan.urdf: not a valid URDF: "));
}

// A model our description accepts but MuJoCo does not (a base too light for MuJoCo's solver).
TEST(SimConfigErrors, AModelMujocoRefusesNamesTheFileAndMujocosReason) {
  const BrokenModel file("featherweight.urdf", R"(<mass value="5.5"/>)",
                         R"(<mass value="1e-20"/>)");
  YAML::Node root = YAML::LoadFile(kGurooConfig);
  root["hal"]["urdf"] = file.path();
  std::string error = "no error";
  try {
    make_mujoco_backend()->configure({root["hal"], kGurooConfig});
  } catch (const settings::ConfigError& e) {
    error = e.what();
  }
  EXPECT_THAT(error,
              HasSubstr(file.path() + ": MuJoCo refused the model: Error: mass and inertia of "
                                      "moving bodies must be larger than mjMINVAL"));
  EXPECT_THAT(error, HasSubstr("pelvis"));
}

}  // namespace
}  // namespace jointd::sim::test
