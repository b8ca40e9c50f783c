// The ILC plugin through the C ABI: its declared parameters, when a cycle is learned from (not the
// first, not a frozen, sparse or broken one), and the learner ops (export/import with refusals,
// reset, checkpoint, rollback).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <string_view>
#include <vector>

#include "ilc_plugin_fixture.hpp"

namespace jointd::test {
namespace {

double max_difference(const std::vector<double>& a, const std::vector<double>& b) {
  double worst = 0;
  for (std::size_t i = 0; i < a.size(); ++i) worst = std::max(worst, std::abs(a[i] - b[i]));
  return worst;
}
bool all_zero(const std::vector<double>& table) {
  return std::all_of(table.begin(), table.end(), [](double u) { return u == 0.0; });
}

TEST(IlcPlugin, DeclaresItsParametersWithTheStatedDefaults) {
  const jointd_controller_descriptor& d = IlcInstance::d();
  EXPECT_STREQ(d.name, "ilc");
  EXPECT_EQ(d.rate, JOINTD_RATE_TRAJECTORY);
  ASSERT_NE(d.learner, nullptr);
  struct Expected {
    std::string_view name;
    double default_value;
    bool runtime;
  };
  const std::array<Expected, 8> expected{{{"nodes", 72, false},
                                          {"harmonics", 2, true},
                                          {"learning_gain", 0.3, true},
                                          {"lead_ticks", 12, true},
                                          {"sensor_delay_ticks", 0, true},
                                          {"max_correction", 0.2, true},
                                          {"rate_limit", 0.02, true},
                                          {"learning", 1, true}}};
  ASSERT_EQ(d.param_count, expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(d.params[i].name, expected[i].name);
    EXPECT_DOUBLE_EQ(d.params[i].default_value, expected[i].default_value) << expected[i].name;
    EXPECT_EQ((d.params[i].flags & JOINTD_PARAM_RUNTIME) != 0, expected[i].runtime)
        << expected[i].name;
  }
  EXPECT_LE(d.params[2].max_value, 1.0) << "the learning gain has a hard upper limit";
}

TEST(IlcPlugin, ConfigureRefusesAGainAboveItsLimit) {
  std::vector<double> values = loader::default_param_values(IlcInstance::d());
  values[2] = 1.5;
  const jointd_create_info info{"l_knee_pitch", IlcInstance::kTaskPeriod};
  void* self = IlcInstance::d().create(&info);
  std::array<char, 256> err{};
  EXPECT_NE(IlcInstance::d().configure(self, values.data(), err.data(), err.size()), 0);
  EXPECT_TRUE(std::string_view(err.data()).starts_with("ilc.learning_gain: 1.5 is outside [0, 1]"))
      << err.data();
  IlcInstance::d().destroy(self);
}

TEST(IlcPlugin, LearnsTheDisturbanceButNotFromTheFirstCycle) {
  IlcInstance ilc;
  ilc.run_cycles(1);  // cycle 0, the first after activation, is not learned from
  EXPECT_TRUE(all_zero(ilc.table()));
  ilc.run_cycles(1);
  EXPECT_FALSE(all_zero(ilc.table()));

  ilc.run_cycles(40);
  // Converged to the disturbance (harmonics 0 and 1, inside the band) at every phase; the
  // correction sent now meets the disturbance of the next tick.
  double worst = 0;
  for (std::size_t k = 0; k < IlcInstance::kTicksPerCycle; ++k) {
    const double next_phase = ilc.phase() + 1.0 / IlcInstance::kTicksPerCycle;
    worst = std::max(worst, std::abs(ilc.tick() - IlcInstance::disturbance(next_phase)));
  }
  EXPECT_LT(worst, 0.001) << "rad, against a disturbance of 0.03 rad peak";
}

TEST(IlcPlugin, FrozenFlagStopsLearningButKeepsTheOutput) {
  IlcInstance ilc;
  ilc.run_cycles(5);
  const std::vector<double> learned = ilc.table();
  ASSERT_FALSE(all_zero(learned));
  // Frozen for ten ticks of a cycle: the whole cycle is not learned from.
  std::vector<double> outputs;
  for (std::size_t k = 1; k < IlcInstance::kTicksPerCycle; ++k) {
    const std::uint32_t frozen = k <= 10 ? JOINTD_SIGNAL_LEARNING_FROZEN : 0u;
    outputs.push_back(ilc.tick(JOINTD_SIGNAL_MOTION_ACTIVE | frozen));
  }
  ilc.run_cycles(1);
  EXPECT_EQ(ilc.table(), learned);
  EXPECT_GT(*std::max_element(outputs.begin(), outputs.begin() + 10), 0.01)
      << "while frozen the learned correction is still applied";
  // The next whole cycle learns again.
  ilc.run_cycles(1);
  EXPECT_NE(ilc.table(), learned);
}

TEST(IlcPlugin, AFrozenTickAtACycleBoundaryLearnsNothingFromTheCycleThatEnded) {
  IlcInstance ilc;
  ilc.run_cycles(5);
  const std::vector<double> learned = ilc.table();
  // The rest of the cycle runs unfrozen, so it would be learned from at the next boundary ...
  const std::size_t boundary = (ilc.cycle() + 1) * IlcInstance::kTicksPerCycle;
  while (ilc.ticks_done() < boundary) ilc.tick();
  // ... but that boundary tick is frozen (a supervisor's roll-back takes effect there).
  ilc.tick(JOINTD_SIGNAL_MOTION_ACTIVE | JOINTD_SIGNAL_LEARNING_FROZEN);
  EXPECT_EQ(ilc.table(), learned) << "the restored table must stay as it was given";
  ilc.run_cycles(2);  // the cycle holding the frozen tick is not learned from; the next one is
  EXPECT_NE(ilc.table(), learned);
}

TEST(IlcPlugin, LearningOffKeepsTheTableAndTheOutput) {
  IlcInstance ilc;
  ilc.run_cycles(5);
  ilc.set("learning", 0);
  const std::vector<double> learned = ilc.table();
  const double before = ilc.tick();
  ilc.run_cycles(3);
  EXPECT_EQ(ilc.table(), learned);
  EXPECT_DOUBLE_EQ(ilc.tick(), before) << "the same phase, three cycles on";
}

TEST(IlcPlugin, AJumpInTheCycleIndexIsAFreshStart) {
  IlcInstance ilc;
  ilc.run_cycles(3);
  const std::vector<double> learned = ilc.table();
  // Half a cycle, then the clock jumps to the next-but-one cycle (a new trajectory): the broken
  // cycle is not used, nor is the first whole cycle after the jump.
  for (std::size_t k = 1; k < IlcInstance::kTicksPerCycle / 2; ++k) ilc.tick();
  ilc.skip_ticks(IlcInstance::kTicksPerCycle * 3 / 2);
  ilc.run_cycles(2);
  EXPECT_EQ(ilc.table(), learned);
  ilc.run_cycles(1);
  EXPECT_NE(ilc.table(), learned);
}

TEST(IlcPlugin, ACycleWithTooFewSamplesIsNotUsed) {
  IlcInstance ilc;
  ilc.run_cycles(3);
  const std::vector<double> learned = ilc.table();
  // Forty ticks of the cycle are missing, though the cycle index does not jump.
  for (std::size_t k = 1; k < 20; ++k) ilc.tick();
  ilc.skip_ticks(40);
  ilc.run_cycles(1);
  EXPECT_EQ(ilc.table(), learned);
  ilc.run_cycles(1);
  EXPECT_NE(ilc.table(), learned);
}

TEST(IlcPlugin, AStopMakesTheNextCycleAFirstCycle) {
  IlcInstance ilc;
  ilc.run_cycles(3);
  const std::vector<double> learned = ilc.table();
  // The motion stops for a third of the cycle: the restart is a first cycle, not learned from.
  for (std::size_t k = 1; k < IlcInstance::kTicksPerCycle / 3; ++k) ilc.tick(0);
  ilc.run_cycles(1);
  EXPECT_EQ(ilc.table(), learned);
  ilc.run_cycles(1);
  EXPECT_NE(ilc.table(), learned);
}

TEST(IlcPlugin, NonFiniteInputIsIgnoredAndItsCycleNotUsed) {
  IlcInstance ilc;
  ilc.run_cycles(3);
  const std::vector<double> learned = ilc.table();
  const double held = ilc.tick();
  jointd_joint_signals io{};
  io.flags = JOINTD_SIGNAL_MOTION_ACTIVE;
  io.motion_period_s = IlcInstance::kMotionPeriod;
  io.motion_cycle = ilc.cycle();
  io.phase = ilc.phase();
  io.position_measured = std::numeric_limits<double>::quiet_NaN();
  IlcInstance::d().update(ilc.self(), &io);
  EXPECT_DOUBLE_EQ(io.position_correction, held);
  ilc.skip_ticks(1);
  ilc.run_cycles(1);
  EXPECT_EQ(ilc.table(), learned);
}

TEST(IlcPluginState, ExportImportRoundTrip) {
  IlcInstance teacher;
  teacher.run_cycles(10);
  const std::vector<std::byte> blob = teacher.export_blob();
  EXPECT_EQ(blob.size(), sizeof(learned::Header) + 72 * sizeof(double));
  learned::Header header;
  std::memcpy(&header, blob.data(), sizeof header);
  EXPECT_STREQ(header.kind.data(), "ilc");
  EXPECT_EQ(header.shape.sizes[0], 72u);
  EXPECT_EQ(header.updates, 9u) << "cycles 1..9 learned from; cycle 0 was the first";

  IlcInstance student;
  std::array<char, 256> err{};
  ASSERT_EQ(
      student.ops().import_state(student.self(), blob.data(), blob.size(), err.data(), err.size()),
      0)
      << err.data();
  EXPECT_EQ(student.table(), teacher.table());
  // Both now give the same correction at the same phase.
  student.skip_ticks(teacher.ticks_done());
  EXPECT_DOUBLE_EQ(student.tick(), teacher.tick());
}

std::string refusal(IlcInstance& target, const std::vector<std::byte>& blob) {
  std::array<char, 256> err{};
  const std::vector<double> before = target.table();
  const int result =
      target.ops().import_state(target.self(), blob.data(), blob.size(), err.data(), err.size());
  EXPECT_NE(result, 0);
  EXPECT_EQ(target.table(), before) << "a refused import leaves the table alone";
  return err.data();
}

TEST(IlcPluginState, ImportRefusesAnotherControllersTable) {
  IlcInstance target;
  target.run_cycles(4);
  const std::vector<double> cells(72, 0.01);
  learned::Shape shape{{72, 0, 0, 0}, {1.0, 0, 0, 0}};
  std::vector<std::byte> blob(learned::blob_size(shape));
  ASSERT_TRUE(learned::write_blob(blob, "fam", "l_knee_pitch", shape, cells, 3));
  EXPECT_EQ(refusal(target, blob), "table of controller 'fam', expected 'ilc'");
}

TEST(IlcPluginState, ImportRefusesAnotherNodeCount) {
  IlcInstance coarse({{"nodes", 36}});
  coarse.run_cycles(4);
  IlcInstance target;
  target.run_cycles(4);
  EXPECT_EQ(refusal(target, coarse.export_blob()), "axis 0 has 36 sets, expected 72");
}

TEST(IlcPluginState, ImportRefusesATruncatedTable) {
  IlcInstance source;
  source.run_cycles(4);
  std::vector<std::byte> blob = source.export_blob();
  blob.resize(blob.size() - sizeof(double));
  IlcInstance target;
  target.run_cycles(4);
  EXPECT_EQ(refusal(target, blob), "size 712 bytes, expected 720 (truncated or padded)");
  blob.resize(100);
  EXPECT_EQ(refusal(target, blob), "truncated: 100 bytes, a header alone is 144");
}

TEST(IlcPluginState, ImportRefusesAnotherJointsTable) {
  IlcInstance hip({}, "l_hip_pitch");
  hip.run_cycles(4);
  IlcInstance knee;
  EXPECT_EQ(refusal(knee, hip.export_blob()),
            "table of joint 'l_hip_pitch', expected 'l_knee_pitch'");
}

TEST(IlcPluginState, RollbackReturnsToTheCheckpointAndDropsTheCycleInProgress) {
  IlcInstance ilc;
  ilc.run_cycles(4);
  ilc.ops().checkpoint(ilc.self());
  const std::vector<double> best = ilc.table();
  ilc.run_cycles(3);
  ASSERT_GT(max_difference(ilc.table(), best), 0.0);
  // Half-way through a cycle measured with the later table: roll back.
  for (std::size_t k = 1; k < IlcInstance::kTicksPerCycle / 2; ++k) ilc.tick();
  ilc.ops().rollback(ilc.self());
  EXPECT_EQ(ilc.table(), best);
  ilc.run_cycles(1);
  EXPECT_EQ(ilc.table(), best) << "the cycle of the discarded table is not learned from";
  ilc.run_cycles(1);
  EXPECT_NE(ilc.table(), best);
}

TEST(IlcPluginState, ResetForgetsTheTable) {
  IlcInstance ilc;
  ilc.run_cycles(6);
  ASSERT_FALSE(all_zero(ilc.table()));
  ilc.ops().reset(ilc.self());
  EXPECT_TRUE(all_zero(ilc.table()));
  EXPECT_DOUBLE_EQ(ilc.tick(), 0.0);
}

}  // namespace
}  // namespace jointd::test
