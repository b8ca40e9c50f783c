// The daemon's fatal-signal guard (app/fatal_signals.hpp), in a child process each: a fault, a
// stack overflow on an RT thread, an abort and an uncaught exception send the socketcan backend's
// disarm frames on its open bus (one end of a socketpair here) and the process still dies of the
// signal; without a guard, or after it is gone, nothing is sent. A backend without a bus (the
// mock's, the simulation's) is not said to have sent any.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <jointd/hal/mock_backend.hpp>
#include <jointd/socketcan/disarm.hpp>
#include <jointd/socketcan/socketcan_backend.hpp>

#include <signal.h>
#include <sys/mman.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstring>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

#include <jointd/rt/rt_thread.hpp>

#include "app/fatal_signals.hpp"

namespace jointd::app {
namespace {

const std::string kGurooFile = std::string(JOINTD_SOURCE_DIR) + "/config/hal/guroo.yaml";

YAML::Node socketcan_hal() {
  YAML::Node hal = YAML::Clone(YAML::LoadFile(kGurooFile)["hal"]);
  hal["backend"] = "socketcan";
  hal["socketcan"] = YAML::Load("{interface: socketpair}");
  return hal;
}

struct Death {
  int signal = 0;                 // the child's terminating signal, 0 if it exited
  std::vector<can_frame> frames;  // what it sent on its bus
  std::string said;               // its standard error
};

// Runs `child` in a child process, its standard error into `death.said`, and waits for it.
void wait_for(Death& death, const std::function<void()>& child) {
  int pipe_fds[2];
  ASSERT_EQ(::pipe(pipe_fds), 0);
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(pipe_fds[1], STDERR_FILENO);
    ::close(pipe_fds[0]);
    child();
    ::_exit(0);
  }
  ::close(pipe_fds[1]);
  char buffer[512];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;) {
    death.said.append(buffer, static_cast<std::size_t>(n));
  }
  ::close(pipe_fds[0]);
  int status = 0;
  ::waitpid(pid, &status, 0);
  death.signal = WIFSIGNALED(status) ? WTERMSIG(status) : 0;
}

// In a child: a socketcan backend on one end of a socketpair, then `die` with the backend.
Death run_child(const std::function<void(hal::Backend&)>& die) {
  const auto [ours, theirs] = socketcan::make_frame_socketpair();
  Death death;
  wait_for(death, [&, fd = theirs, other = ours] {
    ::close(other);
    const YAML::Node node = socketcan_hal();
    auto backend = socketcan::make_socketcan_backend(
        [fd](const hal::HalConfig&, const socketcan::HostSettings&) {
          return socketcan::adopt_frame_socket(fd);
        },
        false);
    backend->configure({node, kGurooFile});
    die(*backend);
  });
  ::close(theirs);
  can_frame frame{};
  while (::recv(ours, &frame, sizeof frame, MSG_DONTWAIT) == static_cast<ssize_t>(sizeof frame)) {
    death.frames.push_back(frame);
  }
  ::close(ours);
  return death;
}

std::vector<can_frame> disarm_frames() {
  const YAML::Node node = socketcan_hal();
  return socketcan::disarm_frames(hal::parse_hal_config({node, kGurooFile}));
}

void expect_disarm_frames(const Death& death) {
  const std::vector<can_frame> expected = disarm_frames();
  ASSERT_EQ(death.frames.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(death.frames[i].can_id, expected[i].can_id) << i;
    EXPECT_EQ(std::memcmp(death.frames[i].data, expected[i].data, 8), 0) << i;
  }
}

// A real fault: a store to a page that allows no access.
void segfault() {
  void* page = ::mmap(nullptr, 4096, PROT_NONE, MAP_PRIVATE | MAP_ANONYMOUS, -1, 0);
  *static_cast<volatile int*>(page) = 1;
}

[[gnu::noinline]] void throw_stray() {
  throw std::runtime_error("stray exception");
}

void throws_in_noexcept() noexcept {
  // The RT loop is noexcept: an exception that escapes it ends in std::terminate.
  throw_stray();
}

TEST(FatalSignals, ASegfaultSendsTheDisarmFramesAndStillKillsTheProcess) {
  const Death death = run_child([](hal::Backend& backend) {
    FatalSignalGuard guard(backend);
    segfault();
  });
  EXPECT_EQ(death.signal, SIGSEGV);
  expect_disarm_frames(death);
}

// Deeper than any stack here (4 KiB a frame): it overflows long before it returns.
[[gnu::noinline]] int overflow(int depth) {
  volatile char frame[4096] = {};
  frame[0] = static_cast<char>(depth);
  if (depth > (1 << 30)) return frame[0];
  return overflow(depth + 1) + frame[0];  // not a tail call: every frame stays
}

TEST(FatalSignals, AStackOverflowOnTheRtThreadSendsTheDisarmFrames) {
  const Death death = run_child([](hal::Backend& backend) {
    FatalSignalGuard guard(backend);
    rt::RtThreadConfig config;
    config.stack_size = 256 << 10;
    config.prefault_stack = 64 << 10;
    config.signal_stack = signal_stack_bytes();
    rt::RtThread thread(config, [](const std::stop_token&) { overflow(0); });
    thread.join();
  });
  EXPECT_EQ(death.signal, SIGSEGV);
  expect_disarm_frames(death);
}

TEST(FatalSignals, AbortSendsTheDisarmFrames) {
  const Death death = run_child([](hal::Backend& backend) {
    FatalSignalGuard guard(backend);
    std::abort();
  });
  EXPECT_EQ(death.signal, SIGABRT);
  expect_disarm_frames(death);
}

TEST(FatalSignals, AnUncaughtExceptionAbortsAndSendsTheDisarmFrames) {
  const Death death = run_child([](hal::Backend& backend) {
    FatalSignalGuard guard(backend);
    throws_in_noexcept();
  });
  EXPECT_EQ(death.signal, SIGABRT);
  expect_disarm_frames(death);
}

TEST(FatalSignals, ABackendWithoutABusIsNotSaidToSendDisarmFrames) {
  Death death;
  wait_for(death, [] {
    const std::unique_ptr<hal::Backend> backend = hal::make_mock_backend();
    FatalSignalGuard guard(*backend);
    throws_in_noexcept();
  });
  EXPECT_EQ(death.signal, SIGABRT);
  EXPECT_NE(death.said.find("jointd: fatal signal ABRT: stopped (no drives to disarm)"),
            std::string::npos)
      << death.said;
  EXPECT_EQ(death.said.find("disarm frames"), std::string::npos) << death.said;

  const Death on_a_bus = run_child([](hal::Backend& backend) {
    FatalSignalGuard guard(backend);
    std::abort();
  });
  EXPECT_NE(on_a_bus.said.find("drives stopped (emergency disarm frames sent)"), std::string::npos)
      << on_a_bus.said;
}

TEST(FatalSignals, ASignalFromOutsideSendsThemToo) {
  const Death death = run_child([](hal::Backend& backend) {
    FatalSignalGuard guard(backend);
    ::kill(::getpid(), SIGBUS);
    ::pause();
  });
  EXPECT_EQ(death.signal, SIGBUS);
  expect_disarm_frames(death);
}

TEST(FatalSignals, NothingIsSentWithoutAGuardOrAfterItIsGone) {
  const Death unguarded = run_child([](hal::Backend&) { segfault(); });
  EXPECT_EQ(unguarded.signal, SIGSEGV);
  EXPECT_TRUE(unguarded.frames.empty());

  const Death after = run_child([](hal::Backend& backend) {
    { FatalSignalGuard guard(backend); }
    segfault();
  });
  EXPECT_EQ(after.signal, SIGSEGV);
  EXPECT_TRUE(after.frames.empty()) << "the previous (default) handlers are back";
}

}  // namespace
}  // namespace jointd::app
