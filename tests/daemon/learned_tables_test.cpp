// Learned tables are never lost, and their checksums stay off the RT thread: a table that is there
// but cannot be read stops the start and is left as it is; every refused table is kept, one
// generation after another; a reset first keeps the table it replaces; an export leaves the RT
// thread unsealed and is sealed by the daemon; a corrupt import is refused before it reaches the
// RT thread. In-process on the mock backend (the control tests' LocalDaemon, ticked by the test),
// and jointd itself for the refused start.
#include <gtest/gtest.h>
#include <unistd.h>

#include <jointd/learned_state.hpp>
#include <jointd/persist/atomic_file.hpp>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "daemon_process.hpp"
#include "local_daemon.hpp"
#include "test_folder.hpp"

namespace jointd::test {
namespace {

namespace fs = std::filesystem;
using control::Json;

const fs::path kConfig = fs::path(JOINTD_SOURCE_DIR) / "tests/control/configs/control_mock.yaml";
constexpr std::size_t kLearnTicks = 125 + 2 * 500;  // settle, then two 2 s cycles of the crouch

class TempDir {
 public:
  TempDir() {
    path_ = jointd::test::test_folder("jointd-tables");
    fs::remove_all(path_);
    fs::create_directories(path_ / "crouch");  // the config's one motion's tables
  }
  ~TempDir() {
    std::error_code ignored;
    fs::permissions(path_ / "crouch/knee.fam.table", fs::perms::owner_all, ignored);
    fs::remove_all(path_);
  }
  const fs::path& path() const { return path_; }
  fs::path table() const { return path_ / "crouch/knee.fam.table"; }

 private:
  fs::path path_;
};

std::vector<std::byte> export_knee(LocalDaemon& daemon, std::size_t motion = 0) {
  const auto call = daemon.tables().gateway().start(tables::LearnerCall::Kind::kExport,
                                                    tables::LearnerRef{0, 0}, motion);
  while (!call->poll()) daemon.tick(1);
  EXPECT_TRUE(call->ok()) << call->error();
  return {call->state().begin(), call->state().end()};
}

// The knee's learned table, saved to its file by a daemon that learned for two cycles.
std::vector<std::byte> learn_and_save(const fs::path& state_dir) {
  LocalDaemon daemon(kConfig, JOINTD_PLUGIN_BUILD_DIR, state_dir);
  daemon.tick(kLearnTicks);
  EXPECT_TRUE(daemon.call("tables.save").contains("result"));
  return persist::read_file(state_dir / "crouch/knee.fam.table");
}

// A knee table that does not fit the config's FAM (another shape): refused at the warm start.
std::vector<std::byte> foreign_table(double fill) {
  const learned::Shape other{{18, 64, 0, 0}, {1.0, 0.1, 0, 0}};
  std::vector<double> cells(other.cell_count(), fill);
  std::vector<std::byte> blob(learned::blob_size(other));
  EXPECT_TRUE(learned::write_blob(blob, "fam", "knee", other, cells, 1));
  EXPECT_TRUE(learned::seal(blob));
  return blob;
}

TEST(LearnedTables, ATableThatIsThereButUnreadableStopsTheStartAndIsLeftAsItIs) {
  TempDir dir;
  fs::create_directory(dir.table());  // there, but read() fails: EISDIR, as root too
  try {
    LocalDaemon daemon(kConfig, JOINTD_PLUGIN_BUILD_DIR, dir.path());
    ADD_FAILURE() << "the warm start went on";
  } catch (const tables::TableFileError& e) {
    const std::string why = e.what();
    EXPECT_NE(why.find(dir.table().string() + ": read " + dir.table().string() +
                       ": Is a directory (errno 21)"),
              std::string::npos)
        << why;
    EXPECT_NE(why.find("jointd does not start"), std::string::npos) << why;
  }
  EXPECT_TRUE(fs::is_directory(dir.table()));
}

TEST(LearnedTables, ATableWithoutReadPermissionStopsTheStart) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads a file whatever its mode";
  TempDir dir;
  const std::vector<std::byte> learned = learn_and_save(dir.path());
  fs::permissions(dir.table(), fs::perms::none);
  EXPECT_THROW(LocalDaemon(kConfig, JOINTD_PLUGIN_BUILD_DIR, dir.path()), tables::TableFileError);
  fs::permissions(dir.table(), fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(persist::read_file(dir.table()), learned);
}

// jointd itself for a second on `config`, its tables in `dir`.
Outcome run_jointd(const TempDir& dir, const fs::path& config) {
  const fs::path with_state = dir.path() / "with-state.yaml";
  std::ofstream(with_state) << "include: " << config.string()
                            << "\ndaemon: {state_dir: " << dir.path().string() << "}\n";
  DaemonProcess jointd({"--config", with_state.string(), "--lockstep", "--duration", "1",
                        "--plugin-dir", JOINTD_PLUGIN_BUILD_DIR},
                       dir.path() / "jointd.log");
  return jointd.wait();
}

// Its log, of a run that ended well.
std::string log_of(const Outcome& outcome) {
  EXPECT_EQ(outcome.exit_code, 0) << outcome.output;
  return outcome.output;
}

TEST(LearnedTables, JointdRefusesToStartOnAnUnreadableTableNamingTheFileAndTheErrno) {
  TempDir dir;
  fs::create_directory(dir.table());
  const Outcome outcome = run_jointd(dir, kConfig);
  EXPECT_EQ(outcome.exit_code, 1) << outcome.output;
  EXPECT_NE(outcome.output.find(dir.table().string() + ": read"), std::string::npos)
      << outcome.output;
  EXPECT_NE(outcome.output.find("(errno 21)"), std::string::npos) << outcome.output;
  EXPECT_TRUE(fs::is_directory(dir.table()));
}

TEST(LearnedTables, EveryRefusedTableIsKeptAsItsOwnGeneration) {
  TempDir dir;
  std::vector<std::vector<std::byte>> refused;
  for (int start = 1; start <= 3; ++start) {
    refused.push_back(foreign_table(0.01 * start));
    persist::write_file_atomically(dir.table(), refused.back());
    LocalDaemon daemon(kConfig, JOINTD_PLUGIN_BUILD_DIR, dir.path());
    EXPECT_FALSE(fs::exists(dir.table()));
  }
  for (int n = 1; n <= 3; ++n) {
    fs::path kept = dir.table();
    kept += ".rejected." + std::to_string(n);
    EXPECT_EQ(persist::read_file(kept), refused[n - 1]) << kept;
  }
}

TEST(LearnedTables, AResetKeepsEachTableItReplaces) {
  TempDir dir;
  LocalDaemon daemon(kConfig, JOINTD_PLUGIN_BUILD_DIR, dir.path());
  daemon.tick(kLearnTicks);
  ASSERT_TRUE(
      daemon.call("learning.set", {{"joints", "knee"}, {"mode", "frozen"}}).contains("result"));
  const std::vector<std::byte> first = export_knee(daemon);
  const Json reset = daemon.call("tables.reset", {{"joints", "knee"}});
  ASSERT_TRUE(reset.contains("result")) << reset;
  fs::path kept = dir.table();
  kept += ".before-reset.1";
  EXPECT_EQ(reset["result"]["tables"][0]["previous"], kept.string());
  EXPECT_EQ(persist::read_file(kept), first);

  ASSERT_TRUE(daemon.call("learning.set", {{"joints", "knee"}, {"mode", "on"}}).contains("result"));
  daemon.tick(2 * 500);
  ASSERT_TRUE(
      daemon.call("learning.set", {{"joints", "knee"}, {"mode", "frozen"}}).contains("result"));
  const std::vector<std::byte> second = export_knee(daemon);
  ASSERT_NE(second, first);
  ASSERT_TRUE(daemon.call("tables.reset", {{"joints", "knee"}}).contains("result"));
  kept.replace_extension(".2");
  EXPECT_EQ(persist::read_file(kept), second);
  EXPECT_EQ(persist::read_file(dir.table().string() + ".before-reset.1"), first);
}

TEST(LearnedTables, AnExportLeavesTheRtThreadUnsealedAndReachesTheCallerSealed) {
  TempDir dir;
  LocalDaemon daemon(kConfig, JOINTD_PLUGIN_BUILD_DIR, dir.path());
  daemon.tick(kLearnTicks);
  const std::vector<std::byte> blob = export_knee(daemon);
  std::array<char, 256> why{};
  EXPECT_TRUE(learned::check_sealed(blob, why)) << why.data();
}

TEST(LearnedTables, ACorruptImportIsRefusedBeforeItReachesTheRtThread) {
  TempDir dir;
  LocalDaemon daemon(kConfig, JOINTD_PLUGIN_BUILD_DIR, dir.path());
  daemon.tick(kLearnTicks);
  std::vector<std::byte> corrupt = export_knee(daemon);
  corrupt.back() ^= std::byte{0x40};
  const std::uint64_t ticks = daemon.loop().counters().ticks;
  const auto call = daemon.tables().gateway().start(tables::LearnerCall::Kind::kImport,
                                                    tables::LearnerRef{0, 0}, 0, corrupt);
  EXPECT_TRUE(call->poll()) << "posted to the RT thread";
  EXPECT_FALSE(call->ok());
  EXPECT_EQ(call->error(), "knee fam (crouch): table refused: payload checksum mismatch (corrupt)");
  EXPECT_EQ(daemon.loop().counters().ticks, ticks);
  // The mailbox is free: the next request goes through.
  EXPECT_FALSE(export_knee(daemon).empty());
}

// The control tests' config with a second motion, `slow`, and `crouch` entries of the crouch.
fs::path two_motions(const TempDir& dir, const std::string& crouch = "") {
  const fs::path config = dir.path() / "two-motions.yaml";
  std::ofstream(config)
      << "include: " << kConfig.string() << "\nmotion: {motions: {"
      << (crouch.empty() ? "" : "crouch: {" + crouch + "}, ") << "slow: {file: "
      << (fs::path(JOINTD_SOURCE_DIR) / "tests/daemon/configs/mock_crouch_motion.yaml").string()
      << ", period_s: 3}}, run: crouch}\n";
  return config;
}

TEST(LearnedTables, EachMotionKeepsItsOwnTableFileAndEachIsWarmStarted) {
  TempDir dir;
  const fs::path config = two_motions(dir);
  std::vector<std::byte> crouch;
  std::vector<std::byte> slow;
  {
    LocalDaemon daemon(config, JOINTD_PLUGIN_BUILD_DIR, dir.path());
    daemon.tick(kLearnTicks);  // the crouch learns
    EXPECT_TRUE(daemon.call("motion.start", Json{{"name", "slow"}}).contains("result"));
    daemon.tick(2 * 250 + 125 + 2 * 750);  // the cycle's end, the blend, two cycles of `slow`
    ASSERT_EQ(daemon.loop().current_motion(), 1u);
    crouch = export_knee(daemon, 0);
    slow = export_knee(daemon, 1);
    EXPECT_NE(crouch, slow) << "slow learned its own table, the crouch's kept";
    const Json running = daemon.call("tables.save");
    EXPECT_EQ(running["result"]["motion"], "slow") << running;
    const Json named = daemon.call("tables.save", Json{{"motion", "crouch"}});
    EXPECT_EQ(named["result"]["motion"], "crouch") << named;
    const Json unknown = daemon.call("tables.save", Json{{"motion", "wave"}});
    EXPECT_NE(unknown.dump().find("'wave' is not one of the motions (crouch, slow)"),
              std::string::npos)
        << unknown;
  }
  EXPECT_EQ(persist::read_file(dir.path() / "crouch/knee.fam.table"), crouch);
  EXPECT_EQ(persist::read_file(dir.path() / "slow/knee.fam.table"), slow);
  LocalDaemon restarted(config, JOINTD_PLUGIN_BUILD_DIR, dir.path());
  EXPECT_EQ(export_knee(restarted, 0), crouch);
  EXPECT_EQ(export_knee(restarted, 1), slow);
}

TEST(LearnedTables, AMotionChangedOnDiskStartsItsTablesAfreshAndSaysSo) {
  TempDir dir;
  const std::vector<std::byte> learned = learn_and_save(dir.path());
  const std::vector<std::byte> hash = persist::read_file(dir.path() / "crouch/motion.hash");
  // Another period is another motion (config/motion_file.hpp's hash).
  const std::string log = log_of(run_jointd(dir, two_motions(dir, "period_s: 3")));
  EXPECT_NE(log.find("motion 'crouch' changed on disk"), std::string::npos) << log;
  EXPECT_NE(log.find("its tables start afresh; 1 old table(s) kept as "
                     "<table>.motion-changed.<n>"),
            std::string::npos)
      << log;
  EXPECT_EQ(persist::read_file(dir.path() / "crouch/knee.fam.table.motion-changed.1"), learned);
  EXPECT_NE(persist::read_file(dir.path() / "crouch/motion.hash"), hash);
  EXPECT_EQ(log.find("motion 'slow' changed"), std::string::npos) << log;
}

TEST(LearnedTables, ATableFromBeforeTablesPerMotionBecomesTheDefaultMotions) {
  TempDir dir;
  const std::vector<std::byte> learned = learn_and_save(dir.path());
  fs::rename(dir.table(), dir.path() / "knee.fam.table");  // where it was before
  fs::remove_all(dir.path() / "crouch");
  const std::string log = log_of(run_jointd(dir, kConfig));
  EXPECT_NE(log.find("knee.fam.table: a table from before tables per motion, now the default "
                     "motion 'crouch''s"),
            std::string::npos)
      << log;
  EXPECT_NE(log.find(dir.table().string() + ": learned table loaded (warm start)"),
            std::string::npos)
      << log;
  EXPECT_FALSE(fs::exists(dir.path() / "knee.fam.table"));
}

}  // namespace
}  // namespace jointd::test
