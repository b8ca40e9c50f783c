// The HAL contract (hal/include/jointd/hal/backend.hpp) that every backend the daemon knows must
// keep, run on each through the daemon's own registry and the shipped GuRoo config: its joints
// and ranges, arming and disarming with the set-point held, every joint valid, the feet, the
// lockstep clock and two runs alike. A new backend is tested by one more line in kBackends.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <jointd/hal/joint_map.hpp>

#include "backends.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <ostream>
#include <set>
#include <string>
#include <vector>

namespace jointd::hal {
namespace {

const std::string kGurooFile = JOINTD_SOURCE_DIR "/config/hal/guroo.yaml";

struct BackendCase {
  const char* backend;  // its name in the daemon's registry
  const char* extra;    // YAML map merged over config/hal/guroo.yaml's `hal`
};

void PrintTo(const BackendCase& c, std::ostream* out) {
  *out << c.backend << " " << c.extra;
}

// `over` merged into `into`, maps key by key.
void merge(YAML::Node into, const YAML::Node& over) {
  for (auto it = over.begin(); it != over.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (it->second.IsMap() && into[key].IsMap()) {
      merge(into[key], it->second);
    } else {
      into[key] = it->second;
    }
  }
}

// Everything simulated the daemon can drive: the mock, Simbody, the CAN boards' firmware over the
// board protocol (around Simbody, its feet on two foot sensor boards) and MuJoCo.
const BackendCase kBackends[] = {
    {"mock", "{mock: {feet: [l_foot, r_foot]}}"},
    {"sim", "{}"},
    {"can_sim",
     "{can_sim: {inner: sim}, sim: {can: {sensor_delay_ticks: 0}}, socketcan: {feet: ["
     "{name: l_foot, board: 0, cells: [[0.11, 0.04, -0.07], [0.11, -0.04, -0.07],"
     " [-0.05, 0.04, -0.07], [-0.05, -0.04, -0.07]]},"
     "{name: r_foot, board: 1, cells: [[0.11, 0.04, -0.07], [0.11, -0.04, -0.07],"
     " [-0.05, 0.04, -0.07], [-0.05, -0.04, -0.07]]}]}}"},
    {"mujoco", "{}"},
};

constexpr double kWeight = 35.0 * 9.81;  // N, GuRoo standing (docs/guroo-model.md)

class Conformance : public ::testing::TestWithParam<BackendCase> {
 protected:
  void SetUp() override { backend_ = configured(); }

  YAML::Node hal_node() const {
    YAML::Node hal = YAML::Clone(YAML::LoadFile(kGurooFile)["hal"]);
    hal["backend"] = GetParam().backend;
    merge(hal, YAML::Load(GetParam().extra));
    return hal;
  }

  std::unique_ptr<Backend> configured() {
    node_ = hal_node();
    std::unique_ptr<Backend> backend = app::backend_registry().create(GetParam().backend);
    backend->configure({node_, kGurooFile});
    return backend;
  }

  // A run's storage and the daemon's tick: read, write, advance.
  struct Run {
    explicit Run(Backend& b)
        : backend(b),
          joints(b.joints().size()),
          boards(b.board_count()),
          feet(b.feet().size()),
          commands(b.joints().size(), 0.0) {
      frame = StateFrame{0, joints, boards, {}, feet};
      backend.read(frame);
      start.resize(joints.size());
      for (std::size_t j = 0; j < joints.size(); ++j) start[j] = joints[j].position;
    }
    void arm() {
      std::string why;
      ASSERT_TRUE(jointd::hal::arm_now(backend, why)) << why;
      for (int k = 0; k < 100 && backend.drives() != Drives::kArmed; ++k) tick(false);
      ASSERT_EQ(backend.drives(), Drives::kArmed);
      backend.read(frame);
    }
    // Holds the joints where they started: DC motors by a PD of the tests' own, servos at their
    // target.
    void hold() {
      const auto info = backend.joints();
      for (std::size_t j = 0; j < info.size(); ++j) {
        commands[j] = info[j].actuator == ActuatorKind::kServo
                          ? start[j]
                          : 300 * (start[j] - joints[j].position) - 3 * joints[j].velocity;
      }
    }
    void tick(bool write = true) {
      if (write) backend.write({commands});
      backend.advance();
      backend.read(frame);
    }
    Backend& backend;
    std::vector<JointState> joints;
    std::vector<BoardHealth> boards;
    std::vector<FootState> feet;
    std::vector<double> commands, start;
    StateFrame frame;
  };

  int ticks(double seconds) const {
    return static_cast<int>(std::lround(seconds / backend_->period()));
  }

  YAML::Node node_;
  std::unique_ptr<Backend> backend_;
};

TEST_P(Conformance, ReportsTheJointMapItWasConfiguredWith) {
  const HalConfig expected = parse_hal_config({node_, kGurooFile});
  const auto joints = backend_->joints();
  ASSERT_EQ(joints.size(), expected.joints.size());
  EXPECT_EQ(backend_->board_count(), expected.boards);
  EXPECT_DOUBLE_EQ(backend_->period(), expected.period_s);
  std::set<std::string> names;
  for (std::size_t j = 0; j < joints.size(); ++j) {
    SCOPED_TRACE(joints[j].name);
    EXPECT_EQ(joints[j].name, expected.joints[j].name);
    EXPECT_EQ(joints[j].actuator, expected.joints[j].actuator);
    EXPECT_EQ(joints[j].board, expected.joints[j].board);
    EXPECT_EQ(joints[j].channel, expected.joints[j].channel);
    EXPECT_EQ(joints[j].command_limit, expected.joints[j].command_limit);
    EXPECT_EQ(joints[j].position_min, expected.joints[j].position_min);
    EXPECT_EQ(joints[j].position_max, expected.joints[j].position_max);
    EXPECT_LT(joints[j].position_min, joints[j].position_max);
    EXPECT_LT(joints[j].board, backend_->board_count());
    names.insert(joints[j].name);
  }
  EXPECT_EQ(names.size(), joints.size());
}

TEST_P(Conformance, StartsInsideEveryRangeWithEveryJointAndBoardValid) {
  Run run(*backend_);
  EXPECT_EQ(backend_->drives(), Drives::kDisarmed);
  run.tick();  // a bus has its boards' first status after one exchange
  const auto joints = backend_->joints();
  for (std::size_t j = 0; j < joints.size(); ++j) {
    SCOPED_TRACE(joints[j].name);
    EXPECT_TRUE(run.joints[j].valid);
    EXPECT_TRUE(std::isfinite(run.joints[j].velocity) && std::isfinite(run.joints[j].current));
    EXPECT_GE(run.joints[j].position, joints[j].position_min);
    EXPECT_LE(run.joints[j].position, joints[j].position_max);
  }
  for (const BoardHealth& board : run.boards) {
    EXPECT_TRUE(board.online);
    EXPECT_FALSE(board.armed);
    EXPECT_EQ(board.fault_bits, 0u);
  }
}

TEST_P(Conformance, ArmsHoldsItsSetPointKeepsEveryJointValidAndDisarms) {
  Run run(*backend_);
  run.arm();
  // Arming moves nothing: a servo's target starts where it is, a motor at 0 V.
  const auto joints = backend_->joints();
  for (int k = 0; k < ticks(1.0); ++k) {
    run.hold();
    run.tick();
    for (std::size_t j = 0; j < joints.size(); ++j) {
      ASSERT_TRUE(run.joints[j].valid) << joints[j].name << " at tick " << k;
    }
  }
  for (std::size_t j = 0; j < joints.size(); ++j) {
    EXPECT_NEAR(run.joints[j].position, run.start[j], 0.035) << joints[j].name;  // 2 degrees
  }
  for (const BoardHealth& board : run.boards) {
    EXPECT_TRUE(board.online);
    EXPECT_TRUE(board.armed);
    EXPECT_EQ(board.fault_bits, 0u);
  }

  jointd::hal::disarm_now(*backend_);
  // Disarmed, a written command drives nothing: once the bus has carried the disarm, no motor
  // carries the 6 A that 10 V would drive (an open bridge carries none, a braking one what the
  // motion induces).
  std::fill(run.commands.begin(), run.commands.end(), 10.0);
  for (int k = 0; k < 5; ++k) run.tick();
  EXPECT_EQ(backend_->drives(), Drives::kDisarmed);
  for (std::size_t j = 0; j < joints.size(); ++j) {
    if (joints[j].actuator == ActuatorKind::kDcMotor) {
      EXPECT_LT(std::abs(run.joints[j].current), 0.5) << joints[j].name;
    }
  }
  for (const BoardHealth& board : run.boards) EXPECT_FALSE(board.armed);
}

TEST_P(Conformance, FeetCarryTheStandingRobot) {
  const auto feet = backend_->feet();
  if (feet.empty()) GTEST_SKIP() << GetParam().backend << " has no foot sensors in this config";
  std::set<std::string> names;
  for (const FootInfo& foot : feet) {
    names.insert(foot.name);
    EXPECT_GE(foot.cells, 1u);
    EXPECT_LE(foot.cells, kMaxFootCells);
    EXPECT_GT(foot.cell_limit, 0.0);
  }
  EXPECT_EQ(names.size(), feet.size());
  Run run(*backend_);
  run.arm();
  for (int k = 0; k < ticks(1.0); ++k) {
    run.hold();
    run.tick();
  }
  double total = 0;
  for (std::size_t f = 0; f < feet.size(); ++f) {
    ASSERT_TRUE(run.feet[f].valid) << feet[f].name;
    double foot_total = 0;
    for (std::size_t c = 0; c < feet[f].cells; ++c) {
      EXPECT_GE(run.feet[f].force[c], 0.0);
      EXPECT_LE(run.feet[f].force[c], feet[f].cell_limit);
      foot_total += run.feet[f].force[c];
    }
    EXPECT_GT(foot_total, 0.2 * kWeight) << feet[f].name << " carries its share";
    total += foot_total;
  }
  EXPECT_NEAR(total, kWeight, 0.15 * kWeight);
}

TEST_P(Conformance, AdvancesExactlyOnePeriodInLockstep) {
  Run run(*backend_);
  const double period = backend_->period();
  EXPECT_EQ(run.frame.time, 0.0);
  for (int k = 1; k <= 25; ++k) {
    run.tick();
    EXPECT_NEAR(run.frame.time, k * period, 1e-12);
    backend_->read(run.frame);  // reading again is no time passing
    EXPECT_NEAR(run.frame.time, k * period, 1e-12);
  }
}

TEST_P(Conformance, TwoRunsOfTheSameConfigAreBitIdentical) {
  std::unique_ptr<Backend> other = configured();
  Run first(*backend_), second(*other);
  first.arm();
  second.arm();
  auto same_base = [](const BaseState& a, const BaseState& b) {
    return a.valid == b.valid && a.roll == b.roll && a.pitch == b.pitch && a.height == b.height &&
           a.placed == b.placed && a.x == b.x && a.y == b.y && a.yaw == b.yaw;
  };
  for (int k = 0; k < ticks(1.0); ++k) {
    // A commanded crouch-like motion, so that the runs have something to differ in.
    for (Run* run : {&first, &second}) {
      run->hold();
      for (double& command : run->commands) command += 2.0 * std::sin(0.05 * k);
      run->tick();
    }
    ASSERT_EQ(first.frame.time, second.frame.time);
    for (std::size_t j = 0; j < first.joints.size(); ++j) {
      ASSERT_EQ(first.joints[j].position, second.joints[j].position) << "tick " << k;
      ASSERT_EQ(first.joints[j].velocity, second.joints[j].velocity) << "tick " << k;
      ASSERT_EQ(first.joints[j].current, second.joints[j].current) << "tick " << k;
    }
    ASSERT_TRUE(same_base(first.frame.base, second.frame.base)) << "tick " << k;
    for (std::size_t f = 0; f < first.feet.size(); ++f) {
      ASSERT_EQ(first.feet[f].valid, second.feet[f].valid) << "tick " << k;
      ASSERT_EQ(first.feet[f].force, second.feet[f].force) << "tick " << k;
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Backends, Conformance, ::testing::ValuesIn(kBackends),
                         [](const auto& info) { return std::string(info.param.backend); });

}  // namespace
}  // namespace jointd::hal
