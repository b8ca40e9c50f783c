// systemd's watchdog tells the truth: jointd in real time on the mock backend, with a fake
// NOTIFY_SOCKET (a datagram socket this test reads) and the slow_io_shim preloaded. WATCHDOG=1
// keeps coming while a table save is stuck in fsync under the state directory, so a slow disk
// never gets a healthy daemon killed; it stops while the loop is frozen, and comes back when the
// loop ticks again.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <utility>
#include <vector>

#include "daemon_process.hpp"
#include "test_folder.hpp"

namespace jointd::test {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// systemd's WatchdogSec for the run: jointd pings every half of it while the loop ticks, and
// systemd would kill the unit after a gap this long.
constexpr auto kWatchdog = 1000ms;
// Generous bounds for what must happen, so a loaded machine does not fail the test.
constexpr auto kPatience = 20s;

class TempDir {
 public:
  TempDir() {
    path_ = jointd::test::test_folder("jointd-wd");
    fs::remove_all(path_);
    fs::create_directories(path_ / "state");
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }

 private:
  fs::path path_;
};

// The NOTIFY_SOCKET systemd would give the unit.
class NotifySocket {
 public:
  explicit NotifySocket(const fs::path& path) : path_(path) {
    fd_ = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, path.c_str(), sizeof address.sun_path - 1);
    EXPECT_EQ(::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address), 0) << path;
  }
  ~NotifySocket() {
    ::close(fd_);
    fs::remove(path_);
  }
  // The next message, or nullopt if none came within `timeout`.
  std::optional<std::string> next(std::chrono::milliseconds timeout) const {
    const timeval tv{static_cast<time_t>(timeout.count() / 1000),
                     static_cast<suseconds_t>(timeout.count() % 1000 * 1000)};
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    char buffer[4096];
    const ssize_t got = ::recv(fd_, buffer, sizeof buffer, 0);
    if (got < 0) return std::nullopt;
    return std::string(buffer, static_cast<std::size_t>(got));
  }
  // Waits for a message containing `what`; false if none came within `timeout`.
  bool wait_for(const std::string& what, std::chrono::milliseconds timeout) const {
    const auto deadline = std::chrono::steady_clock::now() + timeout;
    while (std::chrono::steady_clock::now() < deadline) {
      const auto message = next(std::chrono::duration_cast<std::chrono::milliseconds>(
          deadline - std::chrono::steady_clock::now() + 1ms));
      if (message && message->find(what) != std::string::npos) return true;
    }
    return false;
  }
  // How many WATCHDOG=1 came within `window`.
  int pings_within(std::chrono::milliseconds window) const {
    int pings = 0;
    const auto deadline = std::chrono::steady_clock::now() + window;
    for (auto now = std::chrono::steady_clock::now(); now < deadline;
         now = std::chrono::steady_clock::now()) {
      const auto message =
          next(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - now + 1ms));
      if (message && message->find("WATCHDOG=1") != std::string::npos) ++pings;
    }
    return pings;
  }

 private:
  fs::path path_;
  int fd_ = -1;
};

bool appears(const fs::path& file, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!fs::exists(file)) {
    if (std::chrono::steady_clock::now() >= deadline) return false;
    std::this_thread::sleep_for(10ms);
  }
  return true;
}

// jointd in real time, as systemd would run it with WatchdogSec=kWatchdog, the shim preloaded
// with `shim` (name, value) settings. The environment is the child's only: set for the spawn.
class WatchedDaemon {
 public:
  WatchedDaemon(const TempDir& dir, const std::vector<std::pair<std::string, fs::path>>& shim)
      : socket_(dir.path() / "notify.sock") {
    const fs::path config = dir.path() / "jointd.yaml";
    std::ofstream(config)
        << "include: "
        << (fs::path(JOINTD_SOURCE_DIR) / "tests/daemon/configs/mock_crouch.yaml").string()
        << "\ndaemon: {state_dir: " << (dir.path() / "state").string()
        << ", save_period_s: 0.5, lock_memory: false, rt_priority: 0}\n";
    std::vector<std::string> names{"NOTIFY_SOCKET", "WATCHDOG_USEC", "LD_PRELOAD"};
    ::setenv("NOTIFY_SOCKET", (dir.path() / "notify.sock").c_str(), 1);
    ::setenv("WATCHDOG_USEC", std::to_string(std::chrono::microseconds(kWatchdog).count()).c_str(),
             1);
    ::setenv("LD_PRELOAD", JOINTD_SLOW_IO_SHIM, 1);
    for (const auto& [name, value] : shim) {
      ::setenv(name.c_str(), value.c_str(), 1);
      names.push_back(name);
    }
    jointd_.emplace(std::vector<std::string>{"--config", config.string(), "--plugin-dir",
                                             JOINTD_PLUGIN_BUILD_DIR},
                    dir.path() / "jointd.log");
    for (const std::string& name : names) ::unsetenv(name.c_str());
  }
  const NotifySocket& notify() const { return socket_; }
  Outcome stop() {
    jointd_->signal(SIGTERM);
    return jointd_->wait();
  }
  std::string log() const { return jointd_->log(); }

 private:
  NotifySocket socket_;
  std::optional<DaemonProcess> jointd_;
};

TEST(Watchdog, KeepsPingingWhileATableSaveIsStuckInFsync) {
  TempDir dir;
  const fs::path stalled = dir.path() / "stalled";
  const fs::path release = dir.path() / "release";
  WatchedDaemon jointd(dir, {{"JOINTD_SHIM_STALL_DIR", dir.path() / "state"},
                             {"JOINTD_SHIM_STALLED", stalled},
                             {"JOINTD_SHIM_RELEASE", release}});
  ASSERT_TRUE(jointd.notify().wait_for("READY=1", kPatience)) << jointd.log();
  ASSERT_TRUE(appears(stalled, kPatience)) << "no save reached fsync\n" << jointd.log();
  // The save stays stuck until `release` exists: every ping below comes while it is, each within
  // WatchdogSec of the one before, so systemd would not have killed the daemon.
  int pings = 0;
  while (pings < 5 && jointd.notify().wait_for("WATCHDOG=1", kWatchdog)) ++pings;
  EXPECT_EQ(pings, 5) << "the pings stopped while a save was stuck\n" << jointd.log();
  EXPECT_FALSE(fs::exists(release));

  std::ofstream{release};
  const Outcome outcome = jointd.stop();
  EXPECT_EQ(outcome.exit_code, 0) << outcome.output;
  EXPECT_TRUE(fs::exists(dir.path() / "state/crouch/knee.fam.table")) << outcome.output;
}

TEST(Watchdog, StopsPingingWhileTheLoopIsFrozenAndResumesWhenItTicks) {
  TempDir dir;
  const fs::path freeze = dir.path() / "freeze";
  const fs::path frozen = dir.path() / "frozen";
  WatchedDaemon jointd(dir, {{"JOINTD_SHIM_FREEZE", freeze}, {"JOINTD_SHIM_FROZEN", frozen}});
  ASSERT_TRUE(jointd.notify().wait_for("READY=1", kPatience)) << jointd.log();
  ASSERT_TRUE(jointd.notify().wait_for("WATCHDOG=1", kPatience)) << jointd.log();

  std::ofstream{freeze};
  ASSERT_TRUE(appears(frozen, kPatience)) << jointd.log();
  // At most the one ping for the ticks between the last ping and the freeze; then silence, over
  // three watchdog intervals (systemd would have killed the unit within 1.5).
  EXPECT_LE(jointd.notify().pings_within(3 * kWatchdog), 1);

  fs::remove(freeze);
  EXPECT_TRUE(jointd.notify().wait_for("WATCHDOG=1", kPatience)) << jointd.log();
  const Outcome outcome = jointd.stop();
  EXPECT_EQ(outcome.exit_code, 0) << outcome.output;
}

}  // namespace
}  // namespace jointd::test
