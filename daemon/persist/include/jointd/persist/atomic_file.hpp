// Files that are replaced whole or not at all, for learned tables (FAM, ILC) that must survive a
// kill -9 or a power cut during a save.
//
// A save writes a temporary file in the target's directory, fsyncs it, renames it over the
// target and fsyncs the directory. Readers, and a daemon restarted after a crash, see the previous
// file or the new one, never a mix. A crash can leave the temporary file behind: it is named
// `.<target name>.tmp-XXXXXX` (a dot file, six random characters), never the target's name, so it
// is never loaded by mistake; remove_stale_temp_files() clears them at start-up.
//
// Files set aside are never replaced either: move_aside() and write_new_generation() name them
// `<target name>.<tag>.<n>`, n one past the highest already there (1 for the first), so every
// generation is kept and the highest n is the newest.
//
// Errors throw FileError: what() names the operation, the path and strerror, e.g.
// "rename /var/lib/jointd/.knee.fam.tmp-a1B2c3 -> /var/lib/jointd/knee.fam: No space left on
// device".
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <span>
#include <string>
#include <string_view>
#include <system_error>
#include <vector>

namespace jointd::persist {

class FileError : public std::system_error {
 public:
  // `operation` is what failed on `path`, e.g. "open", "fsync", "rename ... ->".
  FileError(const std::string& operation, std::filesystem::path path, int error);
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  std::filesystem::path path_;
};

// Streams a new version of `target`; nothing changes at `target` until commit(). Destroying an
// uncommitted writer removes its temporary file.
class AtomicFileWriter {
 public:
  explicit AtomicFileWriter(std::filesystem::path target, mode_t mode = 0644);
  ~AtomicFileWriter();
  AtomicFileWriter(const AtomicFileWriter&) = delete;
  AtomicFileWriter& operator=(const AtomicFileWriter&) = delete;

  void write(std::span<const std::byte> bytes);
  // fsync, rename over the target, fsync the directory. The writer is finished afterwards.
  void commit();
  // As commit(), but to the next free `<target>.<tag>.<n>`, replacing nothing; returns its path.
  std::filesystem::path commit_new_generation(std::string_view tag);

  const std::filesystem::path& temp_path() const noexcept { return temp_path_; }

 private:
  void discard() noexcept;
  void sync_and_close();

  std::filesystem::path target_;
  std::filesystem::path temp_path_;
  int fd_ = -1;
};

void write_file_atomically(const std::filesystem::path& target, std::span<const std::byte> bytes,
                           mode_t mode = 0644);

std::vector<std::byte> read_file(const std::filesystem::path& path);

// True if something is at `path` (a symbolic link to nothing counts: its target is missing, not
// the file), false if nothing is; throws FileError when it cannot tell (no permission to search
// the folder, an I/O error).
bool present(const std::filesystem::path& path);

// Renames `file` to the next free `<file>.<tag>.<n>` (never replacing one) and fsyncs the
// directory; returns the new path.
std::filesystem::path move_aside(const std::filesystem::path& file, std::string_view tag);

// Writes `bytes` as the next free `<target>.<tag>.<n>`, atomically (as write_file_atomically) and
// never replacing one; returns its path.
std::filesystem::path write_new_generation(const std::filesystem::path& target,
                                           std::string_view tag, std::span<const std::byte> bytes,
                                           mode_t mode = 0644);

// The prefix of the temporary files of `target`: ".<filename>.tmp-".
std::string temp_file_prefix(const std::filesystem::path& target);

// Deletes temporary files a crashed save of `target` left behind; returns how many. Call it
// before any save can be in progress (at start-up).
std::size_t remove_stale_temp_files(const std::filesystem::path& target);

}  // namespace jointd::persist
