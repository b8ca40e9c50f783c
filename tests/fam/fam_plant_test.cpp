// The temporal-credit result of the paper (section 3.4, results of section 4) in miniature: on a
// joint whose commands arrive d ticks late, FAM with an actuator queue of d ticks learns the
// cyclic load away; without the queue, at the same learning rate, it ends markedly worse.
#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "delayed_joint_plant.hpp"
#include "fam.hpp"

namespace jointd::fam {
namespace {

// Per-cycle RMS tracking error (rad) over `cycles` cycles of the plant under FAM.
std::vector<double> cycle_rms(std::size_t plant_delay, std::uint32_t queue_ticks, int cycles) {
  test::DelayedJointPlant::Config config;
  config.delay_ticks = plant_delay;
  test::DelayedJointPlant plant(config);
  // Paper's table and rule; the error axis scaled so this plant's errors span a few sets.
  Learner learner(36, 64, 2.0);
  learner.set(Settings{.alpha = 0.02,
                       .rule = UpdateRule::kEveryActive,
                       .actuator_delay_ticks = queue_ticks,
                       .max_correction = 0.5});
  const std::size_t ticks = plant.ticks_per_cycle();
  std::vector<double> rms;
  for (int cycle = 0; cycle < cycles; ++cycle) {
    double sum_sq = 0;
    for (std::size_t k = 0; k < ticks; ++k) {
      Learner::Inputs in;
      in.phase = plant.phase();
      in.position_desired = plant.desired(plant.time);
      in.position_measured = plant.position;
      in.period_ticks = static_cast<double>(ticks);
      in.learn = true;
      const double correction = learner.step(in);
      const double error = in.position_desired - plant.position;
      sum_sq += error * error;
      plant.step(correction);
    }
    rms.push_back(std::sqrt(sum_sq / ticks));
  }
  return rms;
}

double mean_of_last(const std::vector<double>& v, std::size_t n) {
  double sum = 0;
  for (std::size_t i = v.size() - n; i < v.size(); ++i) sum += v[i];
  return sum / n;
}

class FamOnDelayedPlant : public ::testing::TestWithParam<std::size_t> {};

TEST_P(FamOnDelayedPlant, ActuatorQueueMatchingTheDelayLearnsTheLoadAway) {
  const std::size_t delay = GetParam();
  const auto with_queue = cycle_rms(delay, static_cast<std::uint32_t>(delay), 40);
  const double settled = mean_of_last(with_queue, 3);
  EXPECT_LT(settled, 0.2 * with_queue.front())
      << "first cycle " << with_queue.front() << " rad, last cycles " << settled << " rad";
}

TEST_P(FamOnDelayedPlant, WithoutActuatorQueueTheSameAlphaEndsMarkedlyWorse) {
  const std::size_t delay = GetParam();
  const double with_queue =
      mean_of_last(cycle_rms(delay, static_cast<std::uint32_t>(delay), 40), 3);
  const double without = mean_of_last(cycle_rms(delay, 0, 40), 3);
  EXPECT_GT(without, 2.0 * with_queue)
      << "with queue " << with_queue << " rad, without " << without;
}

INSTANTIATE_TEST_SUITE_P(Delays, FamOnDelayedPlant, ::testing::Values(6, 12),
                         [](const auto& info) { return "delay" + std::to_string(info.param); });

}  // namespace
}  // namespace jointd::fam
