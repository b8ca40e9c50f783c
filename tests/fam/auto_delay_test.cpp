// The actuator delay measured on line (plugins/abi delay_estimator.hpp) and the learners' `auto`
// delay (FAM's actuator_delay_ticks, ILC's lead_ticks): the estimator on the delayed-joint plant,
// the plugins through the C ABI as the daemon drives them, and their [RT] calls with `auto`
// touching no heap.
#include <gtest/gtest.h>
#include <jointd/controller_abi.h>
#include <jointd/delay_estimator.hpp>
#include <jointd/learned_state.hpp>

#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <string>
#include <vector>

#include "allocation_counter.hpp"
#include "delayed_joint_plant.hpp"
#include "params.hpp"
#include "plugin_loader.hpp"

namespace jointd::test {
namespace {

// The set-point the plant's last step sent (it acts delay_ticks later).
double last_sent(const DelayedJointPlant& plant) {
  return plant.pending[(plant.head + plant.pending.size() - 1) % plant.pending.size()];
}

// Measures the plant's delay over `cycles` of its motion, the learner's correction zero.
plugin::DelayEstimate measure(std::size_t delay_ticks, std::size_t cycles = 1) {
  DelayedJointPlant::Config config;
  config.delay_ticks = delay_ticks;
  DelayedJointPlant plant(config);
  plugin::DelayEstimator estimator;
  estimator.restart(plugin::AutoDelay::kMaxLag);
  for (std::size_t t = 0; t < cycles * plant.ticks_per_cycle(); ++t) {
    if (t > 0) estimator.observe(last_sent(plant), plant.velocity);
    plant.step(0.0);
  }
  EXPECT_TRUE(estimator.finish(plugin::AutoDelay::kMinSamples));
  return estimator.estimate();
}

// A set-point sent in one step acts in the step after delay_ticks more. This plant is noise-free
// and its motion one sine, so the command's changes are smooth too and the peak is the lag of the
// velocity loop at the motion's frequency (6 ticks at delay 0); what shows that the delay is
// measured, not assumed, is that the estimate moves tick for tick with the plant's dead time (to
// 6 ticks; at 12 the loop's own lag shrinks and it reads 16).
TEST(DelayEstimator, FollowsTheDelayOfTheDelayedJointPlantToATick) {
  const double undelayed = measure(0).delay_ticks;
  EXPECT_GE(undelayed, 1.0);
  for (const std::size_t delay : {1u, 2u, 4u, 6u}) {
    const plugin::DelayEstimate e = measure(delay);
    EXPECT_LE(std::abs(e.delay_ticks - undelayed - static_cast<double>(delay)), 1.0)
        << "plant delay " << delay << ": measured " << e.delay_ticks << ", at 0 " << undelayed;
    EXPECT_GT(e.confidence, 0.5) << "plant delay " << delay;
  }
}

TEST(DelayEstimator, NeedsEnoughTicksAndAChangingCommand) {
  plugin::DelayEstimator estimator;
  estimator.restart(plugin::AutoDelay::kMaxLag);
  for (int t = 0; t < 200; ++t) estimator.observe(0.5, 0.5);  // nothing changes
  EXPECT_FALSE(estimator.finish(plugin::AutoDelay::kMinSamples));
  estimator.restart(plugin::AutoDelay::kMaxLag);
  for (int t = 0; t < 40; ++t) estimator.observe(std::sin(t * 0.3), std::sin((t - 3) * 0.3));
  EXPECT_FALSE(estimator.finish(plugin::AutoDelay::kMinSamples)) << "40 ticks < kMinSamples";
  EXPECT_EQ(estimator.estimates(), 0u);
}

const loader::ControllerPlugin& plugin_named(const char* name) {
  static const std::array dirs{std::filesystem::path(JOINTD_PLUGIN_BUILD_DIR)};
  static const loader::ControllerPlugin fam = loader::load_controller_plugin_by_name("fam", dirs);
  static const loader::ControllerPlugin ilc = loader::load_controller_plugin_by_name("ilc", dirs);
  return std::string(name) == "fam" ? fam : ilc;
}

// A learner plugin on the delayed-joint plant, driven tick by tick as the daemon's trajectory task
// drives it: io.velocity_setpoint holds the set-point the last tick sent, cycle 0 frozen.
class PluginOnPlant {
 public:
  PluginOnPlant(const char* controller, const char* delay_param, std::size_t plant_delay)
      : PluginOnPlant(controller, delay_param, [&] {
          DelayedJointPlant::Config config;
          config.delay_ticks = plant_delay;
          return config;
        }()) {}
  PluginOnPlant(const char* controller, const char* delay_param,
                const DelayedJointPlant::Config& plant)
      : d_(plugin_named(controller).descriptor()),
        values_(loader::default_param_values(d_)),
        plant_(plant) {
    EXPECT_EQ(loader::set_param(d_, values_, delay_param, std::string_view("auto")), "");
    if (std::string(controller) == "fam") {
      // The project's default FAM (config/fam-default.yaml): its correction follows the phase.
      for (const auto& [name, value] :
           {std::pair{"error_sets", "2"}, std::pair{"alpha", "0.5"},
            std::pair{"alpha_mode", "per_cycle"}, std::pair{"update_rule", "weighted"}}) {
        EXPECT_EQ(loader::set_param(d_, values_, name, std::string_view(value)), "") << name;
      }
    }
    const jointd_create_info info{"l_knee_pitch", DelayedJointPlant::kTrajectoryDt};
    self_ = d_.create(&info);
    std::array<char, 256> err{};
    EXPECT_EQ(d_.configure(self_, values_.data(), err.data(), err.size()), 0) << err.data();
    d_.activate(self_);
  }
  ~PluginOnPlant() { d_.destroy(self_); }
  PluginOnPlant(const PluginOnPlant&) = delete;
  PluginOnPlant& operator=(const PluginOnPlant&) = delete;

  void tick() {
    const double t = plant_.time;
    io_.phase = plant_.phase();
    io_.motion_period_s = plant_.cfg.period_s;
    io_.motion_cycle = static_cast<std::uint64_t>(t / plant_.cfg.period_s + 1e-9);
    io_.position_desired = plant_.desired(t);
    io_.velocity_desired = plant_.desired_velocity(t);
    io_.position_measured = plant_.position;
    io_.velocity_measured = plant_.velocity;
    // Cycle 0 is the supervisor's warm-up (config/fam-default.yaml): not learned from.
    io_.flags =
        JOINTD_SIGNAL_MOTION_ACTIVE | (io_.motion_cycle == 0 ? JOINTD_SIGNAL_LEARNING_FROZEN : 0u);
    io_.position_correction = 0;
    d_.update(self_, &io_);
    plant_.step(io_.position_correction);
    io_.velocity_setpoint = last_sent(plant_);
  }
  void run_ticks(std::size_t ticks) {
    for (std::size_t i = 0; i < ticks; ++i) tick();
  }
  void run_cycles(std::size_t cycles) { run_ticks(cycles * ticks_per_cycle()); }
  std::size_t ticks_per_cycle() const { return plant_.ticks_per_cycle(); }
  bool estimate(jointd_delay_estimate& out) const {
    return d_.learner->delay_estimate(self_, &out) == 0;
  }
  std::uint64_t updates() const {
    std::vector<std::byte> blob(d_.learner->state_size(self_));
    EXPECT_EQ(d_.learner->export_state(self_, blob.data(), blob.size()), 0);
    std::uint64_t count = 0;
    std::memcpy(&count, blob.data() + offsetof(learned::Header, updates), sizeof count);
    return count;
  }
  // Its parameters with `param` set to `value`, for d().set_params.
  std::vector<double> values_with(const char* param, std::string_view value) const {
    std::vector<double> values = values_;
    EXPECT_EQ(loader::set_param(d_, values, param, value), "");
    return values;
  }
  const jointd_controller_descriptor& d() const { return d_; }
  void* self() const { return self_; }

 private:
  const jointd_controller_descriptor& d_;
  std::vector<double> values_;
  DelayedJointPlant plant_;
  void* self_ = nullptr;
  jointd_joint_signals io_{};
};

// AnswerLag on a known loop: a cyclic motion of 400 ticks whose error repeats, a correction that
// changes from cycle to cycle (its first two harmonics, as a learner's table changes), and a loop
// answering it `dead` ticks late through a first-order lag of `lag` ticks. The estimate is the
// delay at which the correction's change explains the error's, at the correction's frequencies:
// about dead + lag (the centroid of this discrete lag of 10 ticks is 9.5), not the dead time.
std::uint32_t answer_of_loop(std::uint32_t dead, double lag) {
  plugin::AnswerLag answer;
  answer.restart(plugin::AutoDelay::kMaxLag);
  constexpr int kTicks = 400;
  std::vector<double> sent;  // the correction of every tick
  double answered = 0;       // the loop's output
  const double pole = std::exp(-1.0 / lag);
  jointd_joint_signals io{};
  io.flags = JOINTD_SIGNAL_MOTION_ACTIVE;
  for (int t = 0; t < 3 * kTicks; ++t) {
    const int cycle = t / kTicks;
    const double w = 2 * std::numbers::pi * (t % kTicks) / kTicks;
    const double in_force = t >= static_cast<int>(dead) ? sent[t - dead] : 0.0;  // dead >= 1
    answered = pole * answered + (1 - pole) * in_force;
    io.motion_cycle = static_cast<std::uint64_t>(cycle);
    io.position_desired = 0.3 * std::sin(w);
    io.position_measured = io.position_desired - (0.02 * std::cos(w) - answered);
    answer.observe(io, t > 0 ? sent.back() : 0.0);
    sent.push_back(cycle * 0.01 * (std::sin(w) + 0.5 * std::sin(2 * w + 1)));
  }
  plugin::DelayEstimate e;
  EXPECT_TRUE(answer.correlation().peak(plugin::AutoDelay::kMinSamples, e));
  EXPECT_GT(e.confidence, 0.9);
  return e.delay_ticks;
}

TEST(AnswerLag, IsTheDeadTimePlusTheLoopsLagToATick) {
  EXPECT_NEAR(answer_of_loop(5, 0.01), 5.0, 1.0) << "a pure delay";
  EXPECT_NEAR(answer_of_loop(12, 0.01), 12.0, 1.0) << "a pure delay";
  EXPECT_NEAR(answer_of_loop(1, 10), 1 + 9.5, 1.0) << "a first-order loop";
  EXPECT_NEAR(answer_of_loop(4, 10), 4 + 9.5, 1.0) << "a first-order loop";
}

// AutoDelay on `auto` over three cycles of answer_of_loop's motion and correction and the first
// tick of a fourth (which closes the window of cycle 2 against cycle 1), the loop answering 4
// ticks late with `gain` times the correction's change (the velocity signals flat: no dead time
// is measured). The estimate it reports, if any; `ticks` the delay it uses.
bool auto_answer(double gain, std::uint32_t floor, jointd_delay_estimate& out,
                 std::uint32_t& ticks) {
  plugin::AutoDelay delay(12);
  delay.set_auto(true);
  delay.set_floor(floor);
  delay.restart();
  constexpr int kTicks = 400;
  constexpr int kDead = 4;
  std::vector<double> sent;
  jointd_joint_signals io{};
  io.flags = JOINTD_SIGNAL_MOTION_ACTIVE;
  for (int t = 0; t <= 3 * kTicks; ++t) {
    const double w = 2 * std::numbers::pi * (t % kTicks) / kTicks;
    io.motion_cycle = static_cast<std::uint64_t>(t / kTicks);
    io.position_desired = 0.3 * std::sin(w);
    const double answered = t >= kDead ? gain * sent[t - kDead] : 0.0;
    io.position_measured = io.position_desired - (0.02 * std::cos(w) - answered);
    delay.observe(io);
    sent.push_back(static_cast<double>(io.motion_cycle) * 0.01 *
                   (std::sin(w) + 0.5 * std::sin(2 * w + 1)));
    delay.applied(sent.back());
  }
  ticks = delay.ticks();
  return delay.report(out);
}

TEST(AutoDelay, TakesOnlyAnAnswerOfTheCorrectionsOwnSize) {
  jointd_delay_estimate e{};
  std::uint32_t ticks = 0;
  ASSERT_TRUE(auto_answer(1.0, 0, e, ticks)) << "the loop follows the correction one to one";
  EXPECT_EQ(e.delay_ticks, 4u);
  EXPECT_EQ(ticks, 4u);
  EXPECT_GT(e.confidence, plugin::AutoDelay::kMinAnswerCorrelation);
  // The error's change three times the correction's (or a third), at the same correlation:
  // another's doing (a coupled joint's learning, stepping's scatter), not this loop's answer. The
  // learner keeps its default.
  for (const double gain : {3.0, 1 / 3.0}) {
    EXPECT_FALSE(auto_answer(gain, 0, e, ticks)) << gain << ": " << e.delay_ticks << " ticks";
    EXPECT_EQ(ticks, 12u) << gain;
  }
  // A floor (the FAM's: its phase sets' spacing) under the answer in use and reported.
  ASSERT_TRUE(auto_answer(1.0, 11, e, ticks));
  EXPECT_EQ(e.delay_ticks, 11u);
  EXPECT_EQ(ticks, 11u);
}

TEST(AutoDelay, BothLearnersLearnWithTheirDefaultUntilTheLoopsAnswerIsMeasured) {
  for (const auto& [controller, param] :
       {std::pair{"fam", "actuator_delay_ticks"}, std::pair{"ilc", "lead_ticks"}}) {
    for (const std::size_t delay : {2u, 8u}) {
      PluginOnPlant learner(controller, param, delay);
      jointd_delay_estimate e{};
      learner.run_cycles(2);  // the warm-up, then a cycle learned (the ILC's at its end)
      learner.tick();
      EXPECT_FALSE(learner.estimate(e)) << controller << ": the dead time is not what it uses";
      EXPECT_GT(learner.updates(), 0u) << controller << " learns with its default meanwhile";
      // Then the loop's answer to its changing correction is what it uses and reports.
      for (int cycle = 0; cycle < 6 && !learner.estimate(e); ++cycle) learner.run_cycles(1);
      ASSERT_TRUE(learner.estimate(e)) << controller << ": the loop's answer measured";
      EXPECT_GT(e.delay_ticks, measure(delay).delay_ticks)
          << controller << ": the answer is later than the dead time";
      EXPECT_GE(e.confidence, plugin::AutoDelay::kMinAnswerCorrelation);
      EXPECT_NE(e.delay_ticks, 12u) << controller << ": not its default";
      // A roll-back (the supervisor's) starts a new measurement: its trial cycle against the one
      // rolled back from, then the cycles after until one correlates.
      const std::uint32_t before = e.count;
      learner.d().learner->rollback(learner.self());
      for (int cycle = 0; cycle < 3 && e.count == before; ++cycle) {
        learner.run_cycles(1);
        ASSERT_TRUE(learner.estimate(e));
      }
      EXPECT_EQ(e.count, before + 1)
          << controller << " on the " << delay << "-tick plant: measured again after the roll-back";
    }
  }
}

TEST(AutoDelay, TicksEstimatesAndRollBacksAllocateNothing) {
  for (const auto& [controller, param] :
       {std::pair{"fam", "actuator_delay_ticks"}, std::pair{"ilc", "lead_ticks"}}) {
    PluginOnPlant learner(controller, param, 4);
    learner.tick();
    const std::vector<double> hand_set = learner.values_with(param, "12");
    jointd_delay_estimate e{};
    std::size_t allocations = 0;
    std::uint32_t answers = 0;
    std::uint32_t after_rollback = 0;
    {
      const AllocationScope scope;
      // Learning with the default, the loop's answer.
      learner.run_cycles(8);
      learner.estimate(e);
      answers = e.count;
      learner.d().learner->rollback(learner.self());
      learner.run_cycles(3);
      learner.estimate(e);
      after_rollback = e.count;
      // Hand-set from here: a roll-back's trial cycle measures the dead time.
      learner.d().set_params(learner.self(), hand_set.data());
      learner.d().learner->rollback(learner.self());
      learner.run_cycles(2);
      learner.estimate(e);
      allocations = scope.count();
    }
    EXPECT_EQ(allocations, 0u) << controller;
    EXPECT_GE(answers, 1u) << controller << ": the loop's answer";
    EXPECT_GT(after_rollback, answers) << controller << ": the roll-back's answer";
    EXPECT_GT(e.count, after_rollback) << controller << ": the dead time, hand-set";
  }
}

TEST(AutoDelay, IsAValueOnlyOfTheDelayParameters) {
  const jointd_controller_descriptor& fam = plugin_named("fam").descriptor();
  std::vector<double> values = loader::default_param_values(fam);
  EXPECT_EQ(loader::set_param(fam, values, "actuator_delay_ticks", std::string_view("auto")), "");
  const std::size_t index = *loader::find_param(fam, "actuator_delay_ticks");
  EXPECT_EQ(values[index], JOINTD_PARAM_AUTO_VALUE);
  EXPECT_EQ(loader::format_param_value(fam.params[index], values[index]), "auto");
  EXPECT_EQ(loader::set_param(fam, values, "alpha", std::string_view("auto")),
            "fam.alpha: \"auto\" is not a number");
  EXPECT_EQ(loader::set_param(fam, values, "actuator_delay_ticks", std::string_view("-2")),
            "fam.actuator_delay_ticks: -2 is outside [0, 63] ticks");
  const jointd_controller_descriptor& ilc = plugin_named("ilc").descriptor();
  std::vector<double> ilc_values = loader::default_param_values(ilc);
  EXPECT_EQ(loader::set_param(ilc, ilc_values, "lead_ticks", std::string_view("auto")), "");
  EXPECT_NE(loader::set_param(ilc, ilc_values, "sensor_delay_ticks", std::string_view("auto")), "");
}

}  // namespace
}  // namespace jointd::test
