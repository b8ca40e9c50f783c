#include "app/output_paths.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <fmt/format.h>

#include <cerrno>
#include <cstring>
#include <system_error>

namespace jointd::app {

namespace {

std::string reason(const std::filesystem::path& path, int error) {
  const char* name = strerrorname_np(error);
  return fmt::format("{}: {} ({})", std::filesystem::absolute(path).string(), std::strerror(error),
                     name != nullptr ? name : "errno " + std::to_string(error));
}

}  // namespace

std::optional<std::string> unwritable_file(const std::filesystem::path& file) {
  std::error_code ignored;
  const bool existed = std::filesystem::exists(file, ignored);
  const int fd = ::open(file.c_str(), O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd < 0) return reason(file, errno);
  ::close(fd);
  if (!existed) ::unlink(file.c_str());
  return std::nullopt;
}

std::optional<std::string> unwritable_directory(const std::filesystem::path& dir) {
  std::error_code error;
  std::filesystem::create_directories(dir, error);
  if (error) return reason(dir, error.value());
  if (::access(dir.c_str(), W_OK | X_OK) != 0) return reason(dir, errno);
  return std::nullopt;
}

}  // namespace jointd::app
