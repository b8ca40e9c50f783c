#include <jointd/persist/atomic_file.hpp>

#include <gtest/gtest.h>

#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

namespace jointd::persist {
namespace {

namespace fs = std::filesystem;

std::vector<std::byte> bytes_of(const std::string& text) {
  std::vector<std::byte> bytes(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) bytes[i] = static_cast<std::byte>(text[i]);
  return bytes;
}

// A table-sized blob of one repeated byte, so a mix of two versions would show.
std::vector<std::byte> filled(std::size_t size, unsigned char value) {
  return std::vector<std::byte>(size, static_cast<std::byte>(value));
}

std::vector<std::string> names_in(const fs::path& directory) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(directory)) {
    names.push_back(entry.path().filename().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string pattern = (fs::temp_directory_path() / "jointd-persist-XXXXXX").string();
    ASSERT_NE(mkdtemp(pattern.data()), nullptr);
    directory_ = pattern;
    target_ = directory_ / "knee.fam";
  }
  void TearDown() override { fs::remove_all(directory_); }

  fs::path directory_;
  fs::path target_;
};

TEST_F(AtomicFile, RoundTripLeavesOnlyTheTarget) {
  write_file_atomically(target_, bytes_of("first version"));
  EXPECT_EQ(read_file(target_), bytes_of("first version"));
  write_file_atomically(target_, bytes_of("second"));
  EXPECT_EQ(read_file(target_), bytes_of("second"));
  EXPECT_EQ(names_in(directory_), std::vector<std::string>{"knee.fam"});
}

TEST_F(AtomicFile, EmptyAndLargeContentsRoundTrip) {
  write_file_atomically(target_, {});
  EXPECT_TRUE(read_file(target_).empty());
  const auto large = filled(5 << 20, 0x5a);
  write_file_atomically(target_, large);
  EXPECT_EQ(read_file(target_), large);
}

TEST_F(AtomicFile, TheFileGetsTheModeAskedFor) {
  write_file_atomically(target_, bytes_of("x"), 0640);
  struct stat info {};
  ASSERT_EQ(stat(target_.c_str(), &info), 0);
  EXPECT_EQ(info.st_mode & 0777, 0640u);
}

TEST_F(AtomicFile, AnUncommittedWriterChangesNothingAndCleansUp) {
  write_file_atomically(target_, bytes_of("old"));
  {
    AtomicFileWriter writer(target_);
    writer.write(bytes_of("new and never committed"));
    EXPECT_TRUE(fs::exists(writer.temp_path()));
    EXPECT_EQ(writer.temp_path().filename().string().rfind(".knee.fam.tmp-", 0), 0u);
  }
  EXPECT_EQ(read_file(target_), bytes_of("old"));
  EXPECT_EQ(names_in(directory_), std::vector<std::string>{"knee.fam"});
}

TEST_F(AtomicFile, StreamedChunksFormOneFile) {
  AtomicFileWriter writer(target_);
  writer.write(bytes_of("header|"));
  writer.write(bytes_of("table"));
  writer.commit();
  EXPECT_EQ(read_file(target_), bytes_of("header|table"));
  EXPECT_THROW(writer.write(bytes_of("late")), FileError);
}

TEST_F(AtomicFile, ErrorsNameTheOperationThePathAndTheReason) {
  try {
    read_file(directory_ / "missing.fam");
    FAIL() << "no exception";
  } catch (const FileError& e) {
    EXPECT_EQ(e.code(), std::errc::no_such_file_or_directory);
    EXPECT_EQ(e.path(), directory_ / "missing.fam");
    EXPECT_EQ(std::string(e.what()),
              "open " + (directory_ / "missing.fam").string() + ": No such file or directory");
  }
  try {
    write_file_atomically(directory_ / "no-such-dir" / "knee.fam", bytes_of("x"));
    FAIL() << "no exception";
  } catch (const FileError& e) {
    EXPECT_EQ(e.code(), std::errc::no_such_file_or_directory);
    EXPECT_NE(std::string(e.what()).find("no-such-dir/knee.fam"), std::string::npos) << e.what();
  }
  try {
    read_file(directory_);
    FAIL() << "no exception";
  } catch (const FileError& e) {
    EXPECT_EQ(e.code(), std::errc::is_a_directory);
  }
}

TEST_F(AtomicFile, RemovesOnlyItsOwnStaleTempFiles) {
  write_file_atomically(target_, bytes_of("table"));
  for (const char* name : {".knee.fam.tmp-a1B2c3", ".knee.fam.tmp-zzzzzz", ".hip.fam.tmp-a1B2c3",
                           ".knee.fam.tmp-toolong", "knee.fam.tmp-a1B2c3"}) {
    write_file_atomically(directory_ / name, bytes_of("leftover"));
  }
  EXPECT_EQ(remove_stale_temp_files(target_), 2u);
  EXPECT_EQ(names_in(directory_),
            (std::vector<std::string>{".hip.fam.tmp-a1B2c3", ".knee.fam.tmp-toolong", "knee.fam",
                                      "knee.fam.tmp-a1B2c3"}));
  EXPECT_EQ(remove_stale_temp_files(directory_ / "missing-dir" / "knee.fam"), 0u);
}

TEST_F(AtomicFile, PresentTellsNothingFromSomethingUnreadable) {
  EXPECT_FALSE(present(target_));
  write_file_atomically(target_, bytes_of("table"));
  EXPECT_TRUE(present(target_));
  fs::create_symlink(directory_ / "unmounted" / "knee.fam", directory_ / "hip.fam");
  EXPECT_TRUE(present(directory_ / "hip.fam")) << "a link to nothing is something that is missing";
  EXPECT_THROW(present(target_ / "below-a-file"), FileError);  // ENOTDIR: cannot tell
}

TEST_F(AtomicFile, MovedAsideFilesKeepEveryGeneration) {
  write_file_atomically(directory_ / "knee.fam.rejected", bytes_of("from an older jointd"));
  write_file_atomically(directory_ / "knee.fam.rejected.x", bytes_of("not a generation"));
  for (const char* version : {"first", "second", "third"}) {
    write_file_atomically(target_, bytes_of(version));
    move_aside(target_, "rejected");
  }
  EXPECT_FALSE(fs::exists(target_));
  EXPECT_EQ(read_file(directory_ / "knee.fam.rejected.1"), bytes_of("first"));
  EXPECT_EQ(read_file(directory_ / "knee.fam.rejected.2"), bytes_of("second"));
  EXPECT_EQ(read_file(directory_ / "knee.fam.rejected.3"), bytes_of("third"));
  EXPECT_EQ(read_file(directory_ / "knee.fam.rejected"), bytes_of("from an older jointd"));
  EXPECT_EQ(read_file(directory_ / "knee.fam.rejected.x"), bytes_of("not a generation"));
}

TEST_F(AtomicFile, ANewGenerationGoesAfterTheNewestAndReplacesNothing) {
  write_file_atomically(directory_ / "knee.fam.before-reset.7", bytes_of("seventh"));
  EXPECT_EQ(write_new_generation(target_, "before-reset", bytes_of("eighth"), 0640),
            directory_ / "knee.fam.before-reset.8");
  EXPECT_EQ(write_new_generation(target_, "before-reset", bytes_of("ninth")),
            directory_ / "knee.fam.before-reset.9");
  EXPECT_EQ(read_file(directory_ / "knee.fam.before-reset.7"), bytes_of("seventh"));
  EXPECT_EQ(read_file(directory_ / "knee.fam.before-reset.8"), bytes_of("eighth"));
  EXPECT_EQ(read_file(directory_ / "knee.fam.before-reset.9"), bytes_of("ninth"));
  EXPECT_EQ(fs::status(directory_ / "knee.fam.before-reset.8").permissions(),
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read);
  EXPECT_EQ(names_in(directory_),
            (std::vector<std::string>{"knee.fam.before-reset.7", "knee.fam.before-reset.8",
                                      "knee.fam.before-reset.9"}));  // no temporary file left
}

// kill -9 while a save is in the middle of writing: the previous table survives whole, no partial
// target appears, and the leftover temp file is recognisable and removed at the next start.
TEST_F(AtomicFile, KillDuringASaveLeavesThePreviousTableIntact) {
  const auto old_table = filled(64 << 10, 0x11);
  write_file_atomically(target_, old_table);

  int ready[2];
  ASSERT_EQ(pipe(ready), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(ready[0]);
    // A slow save: 4 KiB chunks, 1 ms apart, far more than the parent lets it write.
    AtomicFileWriter writer(target_);
    const auto chunk = filled(4 << 10, 0x22);
    for (int i = 0; i < 10000; ++i) {
      writer.write(chunk);
      if (i == 3) {
        const char byte = 1;
        if (write(ready[1], &byte, 1) != 1) _exit(3);
      }
      usleep(1000);
    }
    _exit(4);  // never reached in time; never commits
  }
  close(ready[1]);
  char byte = 0;
  ASSERT_EQ(read(ready[0], &byte, 1), 1) << "the child did not start writing";
  close(ready[0]);
  ASSERT_EQ(kill(child, SIGKILL), 0);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status));
  ASSERT_EQ(WTERMSIG(status), SIGKILL);

  EXPECT_EQ(read_file(target_), old_table);
  const std::vector<std::string> names = names_in(directory_);
  ASSERT_EQ(names.size(), 2u) << "the target and one temp file";
  EXPECT_EQ(names[0].rfind(temp_file_prefix(target_), 0), 0u) << names[0];
  EXPECT_GE(fs::file_size(directory_ / names[0]), 4u * (4 << 10)) << "killed mid-write";
  EXPECT_EQ(names[1], "knee.fam");

  EXPECT_EQ(remove_stale_temp_files(target_), 1u);
  EXPECT_EQ(names_in(directory_), std::vector<std::string>{"knee.fam"});
  write_file_atomically(target_, bytes_of("saved after restart"));
  EXPECT_EQ(read_file(target_), bytes_of("saved after restart"));
}

// kill -9 at arbitrary moments of back-to-back saves of two versions (during write, fsync, rename
// or the directory fsync): the target is always one whole version.
TEST_F(AtomicFile, KillAtAnyMomentOfRepeatedSavesLeavesAWholeVersion) {
  const auto version_a = filled(256 << 10, 0xaa);
  const auto version_b = filled(256 << 10, 0xbb);
  write_file_atomically(target_, version_a);
  for (int trial = 0; trial < 12; ++trial) {
    const pid_t child = fork();
    ASSERT_GE(child, 0);
    if (child == 0) {
      for (int i = 0;; ++i) write_file_atomically(target_, i % 2 == 0 ? version_b : version_a);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2 + 3 * trial));
    ASSERT_EQ(kill(child, SIGKILL), 0);
    int status = 0;
    ASSERT_EQ(waitpid(child, &status, 0), child);
    const auto content = read_file(target_);
    EXPECT_TRUE(content == version_a || content == version_b) << "trial " << trial;
    remove_stale_temp_files(target_);
  }
  EXPECT_EQ(names_in(directory_), std::vector<std::string>{"knee.fam"});
}

}  // namespace
}  // namespace jointd::persist
