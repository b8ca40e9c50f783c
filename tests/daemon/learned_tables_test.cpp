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

namespace jointd::test {
namespace {

namespace fs = std::filesystem;
using control::Json;

const fs::path kConfig = fs::path(JOINTD_SOURCE_DIR) / "tests/control/configs/control_mock.yaml";
constexpr std::size_t kLearnTicks = 125 + 2 * 500;  // settle, then two 2 s cycles of the crouch

class TempDir {
 public:
  TempDir() {
    path_ = fs::temp_directory_path() /
            ("jointd-tables-" + std::to_string(::getpid()) + "-" +
             ::testing::UnitTest::GetInstance()->current_test_info()->name());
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

std::vector<std::byte> export_knee(LocalDaemon& daemon) {
  const auto call = daemon.tables().gateway().start(tables::LearnerCall::Kind::kExport,
                                                    tables::LearnerRef{0, 0}, 0);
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

TEST(LearnedTables, JointdRefusesToStartOnAnUnreadableTableNamingTheFileAndTheErrno) {
  TempDir dir;
  fs::create_directory(dir.table());
  const fs::path config = dir.path() / "jointd.yaml";
  std::ofstream(config) << "include: " << kConfig.string()
                        << "\ndaemon: {state_dir: " << dir.path().string() << "}\n";
  DaemonProcess jointd({"--config", config.string(), "--lockstep", "--duration", "1",
                        "--plugin-dir", JOINTD_PLUGIN_BUILD_DIR},
                       dir.path() / "jointd.log");
  const Outcome outcome = jointd.wait();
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

}  // namespace
}  // namespace jointd::test
