// The run's end table (app/run_report): a run of one motion prints one table over its cycles; a
// run that switched motions prints one per motion, each joint's RMS over that motion's cycles
// only, not one mixed RMS of two motions.
#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "app/run_report.hpp"

namespace jointd::app {
namespace {

std::vector<core::JointStack> one_joint() {
  std::vector<core::JointStack> joints(1);
  joints[0].info.name = "knee";
  return joints;
}

core::CycleRecord cycle(std::uint64_t number, std::uint32_t motion, double rms_deg) {
  core::CycleRecord record;
  record.cycle = number;
  record.motion = motion;
  record.joint_count = 1;
  record.rms[0] = rms_deg * settings::kRadiansPerDegree;
  record.max_abs[0] = 2 * rms_deg * settings::kRadiansPerDegree;
  return record;
}

TEST(RunReport, ARunOfOneMotionHasOneTable) {
  RunReport report(one_joint(), 1);
  report.add(cycle(0, 0, 3));
  report.add(cycle(1, 0, 4));
  const std::string table = report.table({"crouch", "wave"});
  EXPECT_EQ(table.find("motion "), std::string::npos) << table;
  EXPECT_NE(table.find("knee               -               3.536        4.000     8.000"),
            std::string::npos)
      << table;
}

TEST(RunReport, ARunOfTwoMotionsHasATablePerMotion) {
  RunReport report(one_joint(), 1);
  report.add(cycle(0, 0, 3));
  report.add(cycle(1, 0, 4));
  report.add(cycle(0, 1, 10));  // the switch to wave: its cycles count from 0
  const std::string table = report.table({"crouch", "wave"});
  const std::size_t crouch = table.find("motion crouch: 2 cycles\n");
  const std::size_t wave = table.find("motion wave: 1 cycles\n");
  ASSERT_NE(crouch, std::string::npos) << table;
  ASSERT_NE(wave, std::string::npos) << table;
  EXPECT_LT(crouch, wave) << "in the order they ran";
  EXPECT_LT(table.find("knee               -               3.536        4.000     8.000", crouch),
            wave)
      << "the crouch's own cycles: " << table;
  EXPECT_NE(table.find("knee               -              10.000       10.000    20.000", wave),
            std::string::npos)
      << table;
  EXPECT_NE(table.find("3 cycles\n"), std::string::npos) << table;
}

}  // namespace
}  // namespace jointd::app
