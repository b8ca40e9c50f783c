#include <jointd/persist/atomic_file.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <utility>

namespace jointd::persist {

namespace fs = std::filesystem;

namespace {

std::string describe(const std::string& operation, const fs::path& path) {
  return operation + " " + path.string();
}

// The directory the target lives in; "." for a bare file name.
fs::path directory_of(const fs::path& target) {
  const fs::path parent = target.parent_path();
  return parent.empty() ? fs::path(".") : parent;
}

class FileDescriptor {
 public:
  explicit FileDescriptor(int fd) noexcept : fd_(fd) {}
  ~FileDescriptor() {
    if (fd_ >= 0) ::close(fd_);
  }
  FileDescriptor(const FileDescriptor&) = delete;
  FileDescriptor& operator=(const FileDescriptor&) = delete;
  int get() const noexcept { return fd_; }

 private:
  int fd_;
};

void fsync_directory(const fs::path& directory) {
  const FileDescriptor fd(::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC));
  if (fd.get() < 0) throw FileError("open", directory, errno);
  if (::fsync(fd.get()) != 0) throw FileError("fsync", directory, errno);
}

// One past the highest n of the files `<name of base>.<tag>.<n>` beside `base`; 1 if none.
unsigned next_generation(const fs::path& base, std::string_view tag) {
  std::string prefix = base.filename().string();
  prefix += '.';
  prefix += tag;
  prefix += '.';
  unsigned highest = 0;
  std::error_code error;
  for (fs::directory_iterator it(directory_of(base), error);
       !error && it != fs::directory_iterator(); it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (!name.starts_with(prefix)) continue;
    unsigned n = 0;
    const char* first = name.data() + prefix.size();
    const char* last = name.data() + name.size();
    const auto [end, result] = std::from_chars(first, last, n);
    if (result == std::errc() && end == last && first != last && n > highest) highest = n;
  }
  if (error) throw FileError("list", directory_of(base), error.value());
  return highest + 1;
}

// Renames `from` to `to` unless `to` exists (EEXIST then). renameat2's RENAME_NOREPLACE where the
// file system has it, else link and unlink, which refuse an existing name as well.
int rename_no_replace(const fs::path& from, const fs::path& to) {
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return 0;
  if (errno != EINVAL && errno != ENOSYS) return errno;
  if (::link(from.c_str(), to.c_str()) != 0) return errno;
  return ::unlink(from.c_str()) == 0 ? 0 : errno;
}

// Renames `from` to the next free `<base>.<tag>.<n>`; the directory is fsynced.
fs::path rename_to_new_generation(const fs::path& from, const fs::path& base,
                                  std::string_view tag) {
  for (unsigned n = next_generation(base, tag);; ++n) {
    // Appended piecewise: GCC 12 misreports `"." + std::string` under -O2 (-Wrestrict, PR 105329).
    fs::path to = base;
    to += ".";
    to += tag;
    to += ".";
    to += std::to_string(n);
    const int error = rename_no_replace(from, to);
    if (error == EEXIST) continue;  // taken since it was listed
    if (error != 0) throw FileError("rename " + from.string() + " ->", to, error);
    fsync_directory(directory_of(base));
    return to;
  }
}

}  // namespace

FileError::FileError(const std::string& operation, fs::path path, int error)
    : std::system_error(error, std::generic_category(), describe(operation, path)),
      path_(std::move(path)) {}

AtomicFileWriter::AtomicFileWriter(fs::path target, mode_t mode) : target_(std::move(target)) {
  std::string pattern = (directory_of(target_) / (temp_file_prefix(target_) + "XXXXXX")).string();
  fd_ = ::mkostemp(pattern.data(), O_CLOEXEC);
  if (fd_ < 0) throw FileError("create a temporary file for", target_, errno);
  temp_path_ = pattern;
  // mkostemp creates 0600; the table gets the mode asked for (the umask does not apply).
  if (::fchmod(fd_, mode) != 0) {
    const int error = errno;
    discard();
    throw FileError("chmod", temp_path_, error);
  }
}

AtomicFileWriter::~AtomicFileWriter() {
  discard();
}

void AtomicFileWriter::discard() noexcept {
  if (fd_ < 0) return;
  ::close(fd_);
  ::unlink(temp_path_.c_str());
  fd_ = -1;
}

void AtomicFileWriter::write(std::span<const std::byte> bytes) {
  if (fd_ < 0) throw FileError("write to a committed", temp_path_, EBADF);
  while (!bytes.empty()) {
    const ssize_t written = ::write(fd_, bytes.data(), bytes.size());
    if (written < 0) {
      if (errno == EINTR) continue;
      throw FileError("write", temp_path_, errno);
    }
    bytes = bytes.subspan(static_cast<std::size_t>(written));
  }
}

void AtomicFileWriter::sync_and_close() {
  if (fd_ < 0) throw FileError("commit a committed", temp_path_, EBADF);
  if (::fsync(fd_) != 0) throw FileError("fsync", temp_path_, errno);
  // close() can report a deferred write error (NFS); the fd is gone either way.
  const int fd = std::exchange(fd_, -1);
  if (::close(fd) != 0) {
    const int error = errno;
    ::unlink(temp_path_.c_str());
    throw FileError("close", temp_path_, error);
  }
}

fs::path AtomicFileWriter::commit_new_generation(std::string_view tag) {
  sync_and_close();
  try {
    return rename_to_new_generation(temp_path_, target_, tag);
  } catch (...) {
    ::unlink(temp_path_.c_str());
    throw;
  }
}

void AtomicFileWriter::commit() {
  sync_and_close();
  if (::rename(temp_path_.c_str(), target_.c_str()) != 0) {
    const int error = errno;
    ::unlink(temp_path_.c_str());
    throw FileError("rename " + temp_path_.string() + " ->", target_, error);
  }
  fsync_directory(directory_of(target_));
}

void write_file_atomically(const fs::path& target, std::span<const std::byte> bytes, mode_t mode) {
  AtomicFileWriter writer(target, mode);
  writer.write(bytes);
  writer.commit();
}

fs::path write_new_generation(const fs::path& target, std::string_view tag,
                              std::span<const std::byte> bytes, mode_t mode) {
  AtomicFileWriter writer(target, mode);
  writer.write(bytes);
  return writer.commit_new_generation(tag);
}

fs::path move_aside(const fs::path& file, std::string_view tag) {
  return rename_to_new_generation(file, file, tag);
}

bool present(const fs::path& path) {
  struct stat info {};
  if (::lstat(path.c_str(), &info) == 0) return true;
  if (errno == ENOENT) return false;
  throw FileError("stat", path, errno);
}

std::vector<std::byte> read_file(const fs::path& path) {
  const FileDescriptor fd(::open(path.c_str(), O_RDONLY | O_CLOEXEC));
  if (fd.get() < 0) throw FileError("open", path, errno);
  struct stat info {};
  if (::fstat(fd.get(), &info) != 0) throw FileError("stat", path, errno);
  if (S_ISDIR(info.st_mode)) throw FileError("read", path, EISDIR);

  // st_size is a hint: the loop reads to end of file whatever the size turns out to be.
  std::vector<std::byte> bytes(static_cast<std::size_t>(info.st_size) + 1);
  std::size_t filled = 0;
  for (;;) {
    if (filled == bytes.size()) bytes.resize(bytes.size() * 2);
    const ssize_t got = ::read(fd.get(), bytes.data() + filled, bytes.size() - filled);
    if (got < 0) {
      if (errno == EINTR) continue;
      throw FileError("read", path, errno);
    }
    if (got == 0) break;
    filled += static_cast<std::size_t>(got);
  }
  bytes.resize(filled);
  return bytes;
}

std::string temp_file_prefix(const fs::path& target) {
  // Appended piecewise: GCC 12 misreports `"." + std::string` under -O2 (-Wrestrict, PR 105329).
  std::string prefix(1, '.');
  prefix += target.filename().string();
  prefix += ".tmp-";
  return prefix;
}

std::size_t remove_stale_temp_files(const fs::path& target) {
  const fs::path directory = directory_of(target);
  const std::string prefix = temp_file_prefix(target);
  constexpr std::size_t kRandomSuffix = 6;  // mkostemp's XXXXXX
  std::size_t removed = 0;
  std::error_code error;
  for (fs::directory_iterator it(directory, error); !error && it != fs::directory_iterator();
       it.increment(error)) {
    const std::string name = it->path().filename().string();
    if (name.size() != prefix.size() + kRandomSuffix || !name.starts_with(prefix)) continue;
    if (::unlink(it->path().c_str()) != 0) throw FileError("remove", it->path(), errno);
    ++removed;
  }
  // A missing directory has nothing to clean up.
  if (error && error != std::errc::no_such_file_or_directory) {
    throw FileError("list", directory, error.value());
  }
  return removed;
}

}  // namespace jointd::persist
