// The balance estimate over feet placed by a stand-in kinematics: centres of pressure, the
// support polygon of the loaded feet, the body's attitude.
#include "balance/balance_estimator.hpp"

#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <memory>
#include <vector>

namespace jointd::balance {
namespace {

// Two feet whose link frames sit 5 cm either side of the base, `drop` below it, plus joint 0's
// angle along x (so the test sees the angles arrive).
class SideBySide final : public FootKinematics {
 public:
  std::size_t feet() const noexcept override { return 2; }
  void foot_poses(std::span<const double> angles, std::span<Pose> out) const noexcept override {
    for (std::size_t f = 0; f < 2; ++f) {
      out[f] = Pose{};
      out[f].translation = {angles[0], f == 0 ? 0.05 : -0.05, -0.7};
    }
  }
  // Its centre of mass follows joint 0 too, 10 cm above the base.
  bool centre_of_mass(std::span<const double> angles,
                      std::array<double, 3>& out) const noexcept override {
    out = {0.5 * angles[0], 0.01, 0.1};
    return true;
  }
};

// The same feet, with no centre of mass to give.
class MasslessSideBySide final : public FootKinematics {
 public:
  std::size_t feet() const noexcept override { return 2; }
  void foot_poses(std::span<const double> angles, std::span<Pose> out) const noexcept override {
    SideBySide().foot_poses(angles, out);
  }
};

hal::FootInfo sole(std::string name) {
  hal::FootInfo foot;
  foot.name = std::move(name);
  foot.link = foot.name;
  foot.cells = 4;
  foot.cell_position[0] = {0.11, 0.04, -0.06};
  foot.cell_position[1] = {0.11, -0.04, -0.06};
  foot.cell_position[2] = {-0.05, 0.04, -0.06};
  foot.cell_position[3] = {-0.05, -0.04, -0.06};
  foot.cell_limit = 1000;
  return foot;
}

class Estimator : public ::testing::Test {
 protected:
  Estimator() : estimator_(feet_, std::make_unique<SideBySide>(), 1, BalanceSettings{}) {
    joints_[0].position = 0;
    base_.valid = true;
    for (auto& foot : states_) {
      foot.valid = true;
      foot.force = {};
    }
  }
  const BalanceSample& update() { return estimator_.update(joints_, base_, states_); }

  std::vector<hal::FootInfo> feet_{sole("l_foot"), sole("r_foot")};
  BalanceEstimator estimator_;
  std::vector<hal::JointState> joints_{1};
  hal::BaseState base_;
  std::vector<hal::FootState> states_{2};
};

TEST_F(Estimator, EvenLoadPutsTheCentreOfPressureMidwayBetweenTheSoles) {
  for (auto& foot : states_) foot.force = {50, 50, 50, 50};
  const BalanceSample& s = update();
  ASSERT_TRUE(s.valid);
  EXPECT_NEAR(s.load, 400, 1e-9);
  EXPECT_NEAR(s.cop.x, 0.03, 1e-12);
  EXPECT_NEAR(s.cop.y, 0.0, 1e-12);
  EXPECT_NEAR(s.foot_cop[0].y, 0.05, 1e-12);
  EXPECT_NEAR(s.foot_cop[1].y, -0.05, 1e-12);
  EXPECT_NEAR(s.margin, 0.08, 1e-12);  // to the toes and heels; the sides are 9 cm away
}

TEST_F(Estimator, FollowsTheLoadToTheToesAndTheJointAngles) {
  for (auto& foot : states_) foot.force = {90, 90, 10, 10};
  joints_[0].position = 0.02;
  const BalanceSample& s = update();
  EXPECT_NEAR(s.cop.x, 0.02 + 0.11 - 0.16 * 0.1, 1e-12);
  EXPECT_NEAR(s.margin, 0.016, 1e-12);
}

TEST_F(Estimator, AnUnloadedFootLeavesTheSupportPolygon) {
  states_[0].force = {100, 100, 100, 100};
  states_[1].force = {1, 1, 1, 1};  // below min_foot_load_n
  const BalanceSample& s = update();
  ASSERT_TRUE(s.valid);
  EXPECT_NEAR(s.cop.y, 0.05, 1e-12);
  EXPECT_NEAR(s.margin, 0.04, 1e-12);  // the left sole alone: 4 cm to its sides
  EXPECT_EQ(estimator_.support().vertices().size(), 4u);
}

TEST_F(Estimator, ProjectsThroughThePitchedBody) {
  for (auto& foot : states_) foot.force = {50, 50, 50, 50};
  base_.pitch = 0.1;  // the body leans forward: the feet, below it, lie behind its origin
  const BalanceSample& s = update();
  // A cell's x on the ground: cos(p) x + sin(p) z, with z = -0.76 below the base.
  EXPECT_NEAR(s.cop.x, std::cos(0.1) * 0.03 + std::sin(0.1) * -0.76, 1e-12);
  EXPECT_NEAR(s.margin, std::cos(0.1) * 0.08, 1e-12);
}

// The centre of mass and the feet's origins (their ankles) are levelled like the cells, for the
// gait stabiliser's divergent component of motion; which feet carry load is told apart.
TEST_F(Estimator, LevelsTheCentreOfMassAndTheAnklesThroughThePitchedBody) {
  states_[0].force = {50, 50, 50, 50};
  states_[1].force = {1, 1, 1, 1};  // below min_foot_load_n
  joints_[0].position = 0.02;
  base_.pitch = 0.1;
  estimator_.measure_centre_of_mass(true);
  const BalanceSample& s = update();
  ASSERT_TRUE(s.com_valid);
  EXPECT_NEAR(s.com.x, std::cos(0.1) * 0.01 + std::sin(0.1) * 0.1, 1e-12);
  EXPECT_NEAR(s.com.y, 0.01, 1e-12);
  for (std::size_t f = 0; f < 2; ++f) {
    EXPECT_NEAR(s.foot_origin[f].x, std::cos(0.1) * 0.02 + std::sin(0.1) * -0.7, 1e-12);
    EXPECT_NEAR(s.foot_origin[f].y, f == 0 ? 0.05 : -0.05, 1e-12);
  }
  EXPECT_TRUE(s.foot_loaded[0]);
  EXPECT_FALSE(s.foot_loaded[1]);
}

TEST(BalanceEstimatorSetUp, AModelWithoutMassesGivesNoCentreOfMass) {
  const std::vector<hal::FootInfo> feet{sole("l_foot"), sole("r_foot")};
  BalanceEstimator estimator(feet, std::make_unique<MasslessSideBySide>(), 1, {});
  estimator.measure_centre_of_mass(true);
  std::vector<hal::JointState> joints(1);
  hal::BaseState base;
  base.valid = true;
  std::vector<hal::FootState> states(2);
  for (auto& foot : states) {
    foot.valid = true;
    foot.force = {50, 50, 50, 50};
  }
  const BalanceSample& s = estimator.update(joints, base, states);
  EXPECT_TRUE(s.valid);
  EXPECT_FALSE(s.com_valid);
}

TEST_F(Estimator, NothingToTellWithoutAttitudeFeetOrLoad) {
  for (auto& foot : states_) foot.force = {50, 50, 50, 50};
  base_.valid = false;
  EXPECT_FALSE(update().valid);
  base_.valid = true;
  states_[1].valid = false;
  EXPECT_FALSE(update().valid);
  states_[1].valid = true;
  for (auto& foot : states_) foot.force = {};
  EXPECT_FALSE(update().valid);
}

TEST(BalanceEstimatorSetUp, RefusesKinematicsForOtherFeet) {
  const std::vector<hal::FootInfo> one{sole("l_foot")};
  EXPECT_THROW(BalanceEstimator(one, std::make_unique<SideBySide>(), 1, {}), std::invalid_argument);
}

}  // namespace
}  // namespace jointd::balance
