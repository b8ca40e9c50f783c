#include <jointd/rt/rt_thread.hpp>
#include <jointd/rt/syscall_filter.hpp>

#include <gtest/gtest.h>

#include <pthread.h>
#include <sched.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <fstream>
#include <stdexcept>
#include <string>

namespace jointd::rt {
namespace {

using Status = SetupStep::Status;

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kSanitized = true;  // lock_memory() reports ENOSYS: mlockall is intercepted
#else
constexpr bool kSanitized = false;
#endif

struct ObservedScheduling {
  int policy = -1;
  int priority = -1;
  int cpus_allowed = 0;
};

ObservedScheduling observe_this_thread() {
  ObservedScheduling seen;
  sched_param param{};
  pthread_getschedparam(pthread_self(), &seen.policy, &param);
  seen.priority = param.sched_priority;
  cpu_set_t set;
  CPU_ZERO(&set);
  pthread_getaffinity_np(pthread_self(), sizeof(set), &set);
  seen.cpus_allowed = CPU_COUNT(&set);
  return seen;
}

// Runs a thread that records how it is scheduled and returns; the report and the observation.
std::pair<RtThreadReport, ObservedScheduling> run_observing(const RtThreadConfig& config) {
  ObservedScheduling seen;
  RtThread thread(config, [&](const std::stop_token&) { seen = observe_this_thread(); });
  thread.join();
  return {thread.report(), seen};
}

TEST(RtThread, WithoutRealTimeSettingsNothingIsRequestedOrRefused) {
  const auto [report, seen] = run_observing(RtThreadConfig{});
  EXPECT_EQ(report.scheduler.status, Status::kNotRequested);
  EXPECT_EQ(report.affinity.status, Status::kNotRequested);
  EXPECT_FALSE(report.real_time());
  EXPECT_TRUE(report.warnings().empty());
  EXPECT_EQ(seen.policy, SCHED_OTHER);
}

TEST(RtThread, PrefaultsTheStackItWasAskedTo) {
  RtThreadConfig config;
  config.stack_size = 1 << 20;
  config.prefault_stack = 256 << 10;
  const auto [report, seen] = run_observing(config);
  if (kSanitized) {
    EXPECT_GT(report.stack_prefaulted, 0u);  // TSan's thread-local storage takes ~800 KiB
  } else {
    EXPECT_EQ(report.stack_prefaulted, config.prefault_stack);
  }
}

// The thread's TLS and descriptor sit in its stack, so a prefault of nearly all of stack_size is
// cut to what is really there instead of running into the guard page. (glibc may hand out a
// larger cached stack, in which case nothing needs cutting; TSan builds always cut.)
TEST(RtThread, APrefaultOfNearlyTheWholeStackStaysInsideIt) {
  RtThreadConfig config;
  config.stack_size = 512 << 10;
  config.prefault_stack = config.stack_size - (64 << 10);
  const auto [report, seen] = run_observing(config);
  EXPECT_GT(report.stack_prefaulted, 0u);
  EXPECT_LE(report.stack_prefaulted, config.prefault_stack);
  EXPECT_EQ(seen.policy, SCHED_OTHER) << "the body ran";
}

TEST(RtThread, RunsTheBodyUntilStopIsRequested) {
  std::atomic<int> loops{0};
  RtThread thread(RtThreadConfig{}, [&](const std::stop_token& stop) {
    while (!stop.stop_requested()) {
      loops.fetch_add(1);
      usleep(100);
    }
  });
  while (loops.load() < 3) usleep(100);
  thread.request_stop();
  thread.join();
  EXPECT_GE(loops.load(), 3);
  EXPECT_EQ(thread.failure(), "");
}

// Root here, so SCHED_FIFO is normally granted; where it is not, the refusal is what this checks.
TEST(RtThread, AppliesSchedFifoAndAffinityWhenPermitted) {
  RtThreadConfig config;
  config.name = "jointd-rt-test";
  config.priority = 10;
  config.cpus = {0};
  const auto [report, seen] = run_observing(config);
  EXPECT_EQ(report.scheduler.request, "SCHED_FIFO priority 10");
  EXPECT_EQ(report.affinity.request, "CPU affinity {0}");
  ASSERT_EQ(report.affinity.status, Status::kApplied);
  EXPECT_EQ(seen.cpus_allowed, 1);
  if (report.scheduler.refused()) {
    EXPECT_EQ(report.scheduler.error, EPERM);
    EXPECT_FALSE(report.real_time());
    GTEST_SKIP() << "SCHED_FIFO not permitted here: " << report.scheduler.warning();
  }
  EXPECT_EQ(report.scheduler.status, Status::kApplied);
  EXPECT_TRUE(report.real_time());
  EXPECT_TRUE(report.warnings().empty());
  EXPECT_EQ(seen.policy, SCHED_FIFO);
  EXPECT_EQ(seen.priority, 10);
}

TEST(RtThread, AnInvalidPriorityIsReportedAndTheThreadRunsOn) {
  RtThreadConfig config;
  config.priority = 150;
  const auto [report, seen] = run_observing(config);
  EXPECT_TRUE(report.scheduler.refused());
  EXPECT_EQ(report.scheduler.error, EINVAL);
  ASSERT_EQ(report.warnings().size(), 1u);
  EXPECT_EQ(report.warnings()[0],
            "SCHED_FIFO priority 150 refused: Invalid argument (SCHED_FIFO priorities are 1..99)");
  EXPECT_EQ(seen.policy, SCHED_OTHER) << "the body ran, at normal priority";
}

TEST(RtThread, ACpuOutsideTheAllowedSetIsReportedAndTheThreadRunsOn) {
  RtThreadConfig config;
  config.cpus = {CPU_SETSIZE - 1};
  const auto [report, seen] = run_observing(config);
  EXPECT_TRUE(report.affinity.refused());
  EXPECT_EQ(report.affinity.error, EINVAL);
  ASSERT_EQ(report.warnings().size(), 1u);
  EXPECT_NE(report.warnings()[0].find("CPU affinity {1023} refused: Invalid argument"),
            std::string::npos)
      << report.warnings()[0];
  EXPECT_GT(seen.cpus_allowed, 0);
}

// What a container without CAP_SYS_NICE / CAP_IPC_LOCK, or an unprivileged user without
// LimitRTPRIO / LimitMEMLOCK, sees: a child process drops root and both are refused with EPERM.
TEST(RtThread, WithoutPrivilegesSchedFifoAndMlockallAreRefusedNotFatal) {
  if (geteuid() != 0) GTEST_SKIP() << "needs root to drop privileges in a child";
  int pipe_fds[2];
  ASSERT_EQ(pipe(pipe_fds), 0);
  const pid_t child = fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    close(pipe_fds[0]);
    const rlimit none{0, 0};
    if (setrlimit(RLIMIT_RTPRIO, &none) != 0 || setrlimit(RLIMIT_MEMLOCK, &none) != 0 ||
        setgid(65534) != 0 || setuid(65534) != 0) {
      _exit(2);
    }
    RtThreadConfig config;
    config.priority = 20;
    bool body_ran = false;
    RtThread thread(config, [&](const std::stop_token&) { body_ran = true; });
    thread.join();
    const SetupStep memory = lock_memory();
    const int result[4] = {thread.report().scheduler.error, memory.error,
                           static_cast<int>(memory.status), body_ran ? 1 : 0};
    const bool sent = write(pipe_fds[1], result, sizeof(result)) == sizeof(result);
    _exit(sent ? 0 : 3);
  }
  close(pipe_fds[1]);
  int result[4] = {};
  const ssize_t got = read(pipe_fds[0], result, sizeof(result));
  close(pipe_fds[0]);
  int status = 0;
  ASSERT_EQ(waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFEXITED(status));
  ASSERT_EQ(WEXITSTATUS(status), 0) << "2: could not drop privileges, 3: pipe";
  ASSERT_EQ(got, static_cast<ssize_t>(sizeof(result)));
  EXPECT_EQ(result[0], EPERM) << "SCHED_FIFO";
  EXPECT_EQ(result[1], kSanitized ? ENOSYS : EPERM) << "mlockall";
  EXPECT_EQ(result[2], static_cast<int>(Status::kRefused));
  EXPECT_EQ(result[3], 1) << "the body ran anyway";
}

TEST(RtThread, RefusalsReadAsActionableWarnings) {
  SetupStep step{.request = "SCHED_FIFO priority 80",
                 .status = Status::kRefused,
                 .error = EPERM,
                 .remedy = "grant CAP_SYS_NICE or raise RLIMIT_RTPRIO; systemd: LimitRTPRIO="};
  EXPECT_EQ(step.warning(),
            "SCHED_FIFO priority 80 refused: Operation not permitted (grant CAP_SYS_NICE or raise "
            "RLIMIT_RTPRIO; systemd: LimitRTPRIO=)");
}

// A refusal names the limit as the process had it; under systemd, that the unit's setting for it
// did not take.
TEST(RtThread, ARefusalNamesTheLimitItFound) {
  SetupStep step{.request = "SCHED_FIFO priority 80",
                 .status = Status::kRefused,
                 .error = EPERM,
                 .remedy = "grant CAP_SYS_NICE or raise RLIMIT_RTPRIO; systemd: LimitRTPRIO=",
                 .limit = RLIMIT_RTPRIO,
                 .limit_found = 0,
                 .limit_needed = 80,
                 .unit_setting = "LimitRTPRIO="};
  ::unsetenv("INVOCATION_ID");
  EXPECT_EQ(step.warning(),
            "SCHED_FIFO priority 80 refused: Operation not permitted (RLIMIT_RTPRIO is 0, the "
            "request needs 80; grant CAP_SYS_NICE or raise RLIMIT_RTPRIO; systemd: LimitRTPRIO=)");
  ::setenv("INVOCATION_ID", "0123456789abcdef", 1);
  EXPECT_NE(step.warning().find("RLIMIT_RTPRIO is 0, the request needs 80: under systemd this is "
                                "the unit's LimitRTPRIO= not applied, which this system's PID 1 "
                                "could not do"),
            std::string::npos);
  ::unsetenv("INVOCATION_ID");
  step.limit = RLIMIT_MEMLOCK;
  step.limit_found = 8 << 20;
  step.limit_needed = RLIM_INFINITY;
  EXPECT_NE(step.warning().find("RLIMIT_MEMLOCK is 8388608 bytes, the request needs unlimited"),
            std::string::npos);
}

TEST(RtThread, ARefusalByTheUnitsSystemCallFilterSaysSo) {
  const SetupStep step{.request = "mlockall(MCL_CURRENT|MCL_FUTURE)",
                       .status = Status::kRefused,
                       .error = kSyscallFilterErrno,
                       .remedy = "allow mlockall (@memlock) in the unit's SystemCallFilter="};
  EXPECT_EQ(step.warning(),
            "mlockall(MCL_CURRENT|MCL_FUTURE) refused: the unit's system call filter forbids it "
            "(SystemCallFilter=, which answers ECHRNG: SystemCallErrorNumber=) (allow mlockall "
            "(@memlock) in the unit's SystemCallFilter=)");
  EXPECT_EQ(describe_errno(EPERM), "Operation not permitted");
}

TEST(RtThread, AnExceptionFromTheBodyEndsTheThreadNotTheProcess) {
  RtThread thread(RtThreadConfig{},
                  [](const std::stop_token&) { throw std::runtime_error("HAL gone"); });
  thread.join();
  EXPECT_EQ(thread.failure(), "HAL gone");
}

TEST(RtThread, RejectsAnInconsistentConfig) {
  RtThreadConfig too_much_prefault;
  too_much_prefault.stack_size = 128 << 10;
  too_much_prefault.prefault_stack = 128 << 10;
  EXPECT_THROW(RtThread(too_much_prefault, [](const std::stop_token&) {}), std::invalid_argument);
  RtThreadConfig negative_cpu;
  negative_cpu.cpus = {-1};
  EXPECT_THROW(RtThread(negative_cpu, [](const std::stop_token&) {}), std::invalid_argument);
}

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
TEST(LockMemory, SanitizerBuildsReportThatTheyCannotLock) {
  const SetupStep step = lock_memory();
  EXPECT_TRUE(step.refused());
  EXPECT_EQ(step.error, ENOSYS);
  EXPECT_NE(step.warning().find("sanitizer builds cannot lock memory"), std::string::npos);
}
#else

std::int64_t locked_kib() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.starts_with("VmLck:")) return std::stoll(line.substr(6));
  }
  return -1;
}

TEST(LockMemory, LocksThePagesOfTheProcessWhenPermitted) {
  const SetupStep step = lock_memory();
  EXPECT_EQ(step.request, "mlockall(MCL_CURRENT|MCL_FUTURE)");
  if (step.refused()) {
    EXPECT_NE(step.warning().find("LimitMEMLOCK=infinity"), std::string::npos);
    GTEST_SKIP() << step.warning();
  }
  EXPECT_EQ(step.status, Status::kApplied);
  EXPECT_GT(locked_kib(), 0);
  munlockall();
}
#endif

}  // namespace
}  // namespace jointd::rt
