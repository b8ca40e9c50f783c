// LD_PRELOAD shim for watchdog_test: makes jointd's state directory stall and its loop freeze, on
// the test's signal, with files as the signals (no FUSE or device-mapper needed).
//
//   JOINTD_SHIM_STALL_DIR  fsync of a learned table's file under this folder (a table save; not
//                          the running marker written at start) blocks until the file
//                          JOINTD_SHIM_RELEASE exists; JOINTD_SHIM_STALLED is created as it blocks
//   JOINTD_SHIM_FREEZE     while this file exists, clock_nanosleep on the thread named jointd-rt
//                          (the loop's sleep to its next period) does not return;
//                          JOINTD_SHIM_FROZEN is created as it freezes
#include <dlfcn.h>
#include <fcntl.h>
#include <pthread.h>
#include <time.h>
#include <unistd.h>

#include <climits>
#include <cstdlib>
#include <cstring>
#include <string>

namespace {

using ClockNanosleep = int (*)(clockid_t, int, const timespec*, timespec*);
using Fsync = int (*)(int);

ClockNanosleep real_clock_nanosleep() {
  static const auto real = reinterpret_cast<ClockNanosleep>(dlsym(RTLD_NEXT, "clock_nanosleep"));
  return real;
}

bool exists(const char* path) {
  return path != nullptr && ::access(path, F_OK) == 0;
}

void touch(const char* path) {
  if (path == nullptr) return;
  const int fd = ::open(path, O_WRONLY | O_CREAT | O_CLOEXEC, 0644);
  if (fd >= 0) ::close(fd);
}

void pause_a_little() {
  const timespec step{0, 10'000'000};
  real_clock_nanosleep()(CLOCK_MONOTONIC, 0, &step, nullptr);
}

bool a_table_under_stall_dir(int fd) {
  const char* dir = std::getenv("JOINTD_SHIM_STALL_DIR");
  if (dir == nullptr) return false;
  char path[PATH_MAX];
  const std::string link = "/proc/self/fd/" + std::to_string(fd);
  const ssize_t length = ::readlink(link.c_str(), path, sizeof path - 1);
  if (length < 0) return false;
  path[length] = '\0';
  return std::strncmp(path, dir, std::strlen(dir)) == 0 && std::strstr(path, ".table") != nullptr;
}

bool on_the_rt_thread() {
  char name[16] = {};
  return pthread_getname_np(pthread_self(), name, sizeof name) == 0 &&
         std::strcmp(name, "jointd-rt") == 0;
}

}  // namespace

extern "C" int fsync(int fd) {
  static const auto real = reinterpret_cast<Fsync>(dlsym(RTLD_NEXT, "fsync"));
  if (a_table_under_stall_dir(fd)) {
    touch(std::getenv("JOINTD_SHIM_STALLED"));
    while (!exists(std::getenv("JOINTD_SHIM_RELEASE"))) pause_a_little();
  }
  return real(fd);
}

extern "C" int clock_nanosleep(clockid_t clock, int flags, const timespec* request,
                               timespec* remain) {
  const char* freeze = std::getenv("JOINTD_SHIM_FREEZE");
  if (exists(freeze) && on_the_rt_thread()) {
    touch(std::getenv("JOINTD_SHIM_FROZEN"));
    while (exists(freeze)) pause_a_little();
  }
  return real_clock_nanosleep()(clock, flags, request, remain);
}
