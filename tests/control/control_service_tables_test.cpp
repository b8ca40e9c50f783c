// The control socket's learning and table methods on the real control loop: learning switches
// off, freezes and on again; tables round-trip through their files, a table of another shape or
// none is refused with the reason, tables still save after the loop stopped; a restart loads the
// matching table and sets aside one that does not match.
#include <gtest/gtest.h>

#include <jointd/learned_state.hpp>
#include <jointd/persist/atomic_file.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <vector>

#include "control_service_fixture.hpp"

namespace jointd::test {
namespace {

TEST_F(ControlService, LearningOffTakesTheCorrectionOutAndFrozenKeepsTheTable) {
  daemon_.tick(kSettleTicks + 2 * kTicksPerCycle);
  knee_corrections();
  daemon_.tick(50);
  const std::vector<double> learned = knee_corrections();
  ASSERT_TRUE(std::any_of(learned.begin(), learned.end(), [](double c) { return c != 0; }));

  const Json off = daemon_.call("learning.set", {{"joints", "knee"}, {"mode", "off"}});
  EXPECT_EQ(result_of(off)["joints"][0]["mode"], "off");
  knee_corrections();
  daemon_.tick(100);
  for (double c : knee_corrections()) EXPECT_EQ(c, 0.0);
  EXPECT_EQ(result_of(daemon_.call("joints.list"))["joints"][0]["learning"], "off");

  EXPECT_TRUE(
      daemon_.call("learning.set", {{"joints", "legs"}, {"mode", "frozen"}}).contains("result"));
  const std::vector<double> table = cells_of(knee_table());
  daemon_.tick(kTicksPerCycle);
  EXPECT_EQ(cells_of(knee_table()), table);  // applied, not changed
  const std::vector<double> frozen = knee_corrections();
  EXPECT_TRUE(std::any_of(frozen.begin(), frozen.end(), [](double c) { return c != 0; }));

  EXPECT_TRUE(
      daemon_.call("learning.set", {{"joints", "knee"}, {"mode", "on"}}).contains("result"));
  daemon_.tick(kTicksPerCycle);
  EXPECT_NE(cells_of(knee_table()), table);
}

TEST_F(ControlService, TablesSaveResetAndLoadRoundTripThroughTheirFile) {
  daemon_.tick(kSettleTicks + 2 * kTicksPerCycle);
  // Frozen, so the table changes only by the operations under test.
  ASSERT_TRUE(
      daemon_.call("learning.set", {{"joints", "knee"}, {"mode", "frozen"}}).contains("result"));
  const Json saved = daemon_.call("tables.save");
  const Json& entry = result_of(saved)["tables"][0];
  EXPECT_EQ(entry["joint"], "knee");
  EXPECT_EQ(entry["controller"], "fam");
  const std::filesystem::path file = dir_.path() / "crouch/knee.fam.table";
  EXPECT_EQ(entry["file"], file.string());
  const std::vector<std::byte> on_disk = persist::read_file(file);
  EXPECT_EQ(entry["bytes"].get<std::size_t>(), on_disk.size());
  const std::vector<double> learned = cells_of(on_disk);
  ASSERT_TRUE(std::any_of(learned.begin(), learned.end(), [](double c) { return c != 0; }));

  EXPECT_TRUE(daemon_.call("tables.reset", {{"joints", "knee"}}).contains("result"));
  const std::vector<double> reset = cells_of(knee_table());
  EXPECT_TRUE(std::all_of(reset.begin(), reset.end(), [](double c) { return c == 0; }));

  EXPECT_TRUE(daemon_.call("tables.load", {{"controller", "fam"}}).contains("result"));
  EXPECT_EQ(knee_table(), on_disk);
}

TEST_F(ControlService, ATableOfAnotherShapeIsRefusedWithTheReason) {
  const learned::Shape other{{18, 64, 0, 0}, {1.0, 0.1, 0, 0}};
  std::vector<double> cells(other.cell_count(), 0.01);
  std::vector<std::byte> blob(learned::blob_size(other));
  ASSERT_TRUE(learned::write_blob(blob, "fam", "knee", other, cells, 7));
  ASSERT_TRUE(learned::seal(blob));
  persist::write_file_atomically(dir_.path() / "crouch/knee.fam.table", blob);
  const std::vector<std::byte> before = knee_table();

  const Json r = daemon_.call("tables.load");
  EXPECT_EQ(error_code(r), control::kRefused);
  EXPECT_NE(error_text(r).find("knee fam (crouch): table refused: axis 0 has 18 sets, expected 36"),
            std::string::npos)
      << r;
  EXPECT_EQ(knee_table(), before);
}

TEST_F(ControlService, LoadingWithoutATableFileIsAnIoError) {
  const Json r = daemon_.call("tables.load");
  EXPECT_EQ(error_code(r), control::kIoError);
  EXPECT_NE(error_text(r).find("knee fam: cannot load its table: open"), std::string::npos) << r;
}

TEST_F(ControlService, AfterTheLoopStoppedTablesStillSaveAndParametersAreRefused) {
  daemon_.tick(kSettleTicks + kTicksPerCycle);
  EXPECT_EQ(result_of(daemon_.call("daemon.stop"))["stopping"], true);
  daemon_.tick(1000);  // the 0.2 s ramp
  ASSERT_TRUE(daemon_.loop().finished());
  EXPECT_TRUE(daemon_.call("tables.save").contains("result"));
  EXPECT_TRUE(std::filesystem::exists(dir_.path() / "crouch/knee.fam.table"));
  const Json r =
      daemon_.call("params.set", {{"joints", "knee"}, {"param", "fam.alpha"}, {"value", 0.1}});
  EXPECT_EQ(error_code(r), control::kUnavailable);
  EXPECT_EQ(error_code(daemon_.call("motion.stop")), control::kUnavailable);
}
TEST(ControlServiceWarmStart, ARestartLoadsTheMatchingTableAndSetsAsideOneThatDoesNot) {
  TempDir dir;
  std::vector<std::byte> learned;
  {
    LocalDaemon first(kConfig, JOINTD_PLUGIN_BUILD_DIR, dir.path());
    first.tick(kSettleTicks + 2 * kTicksPerCycle);
    ASSERT_TRUE(first.call("tables.save").contains("result"));
    learned = persist::read_file(dir.path() / "crouch/knee.fam.table");
  }
  {
    LocalDaemon second(kConfig, JOINTD_PLUGIN_BUILD_DIR, dir.path());
    ASSERT_TRUE(second.call("tables.save").contains("result"));  // what it started with
    EXPECT_EQ(persist::read_file(dir.path() / "crouch/knee.fam.table"), learned);
  }
  // The same joints with another FAM shape: the table does not match and is kept aside.
  const std::filesystem::path other = dir.path() / "other.yaml";
  std::ofstream(other) << "include: " << kConfig.string()
                       << "\njoints:\n  settings:\n    knee: {fam: {phase_sets: 18}}\n";
  LocalDaemon third(other, JOINTD_PLUGIN_BUILD_DIR, dir.path());
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "crouch/knee.fam.table"));
  EXPECT_EQ(persist::read_file(dir.path() / "crouch/knee.fam.table.rejected.1"), learned);
}

}  // namespace
}  // namespace jointd::test
