// A refused SCHED_FIFO or mlockall ends a run on hardware and is a warning in simulation
// (app/real_time_policy.hpp); the scheduler probe reports what the RT thread would get.
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>

#include "app/real_time_policy.hpp"

namespace jointd::app {
namespace {

rt::SetupStep refused_mlockall() {
  rt::SetupStep step;
  step.request = "mlockall";
  step.status = rt::SetupStep::Status::kRefused;
  step.error = EPERM;
  return step;
}

TEST(RealTimePolicy, ARefusalEndsAHardwareRunAndIsAWarningInSimulation) {
  EXPECT_FALSE(accept_setup(refused_mlockall(), true));
  EXPECT_TRUE(accept_setup(refused_mlockall(), false));
}

TEST(RealTimePolicy, WhatWasAppliedOrNotAskedForIsAccepted) {
  rt::SetupStep applied;
  applied.status = rt::SetupStep::Status::kApplied;
  EXPECT_TRUE(accept_setup(applied, true));
  EXPECT_TRUE(accept_setup(rt::SetupStep{}, true));
}

TEST(RealTimePolicy, TheProbeAsksForWhatTheThreadWould) {
  rt::RtThreadConfig config;
  EXPECT_EQ(probe_scheduler(config).status, rt::SetupStep::Status::kNotRequested);
  // In a child that gave up every right to SCHED_FIFO: no CAP_SYS_NICE as an unprivileged user,
  // RLIMIT_RTPRIO 0.
  const pid_t child = ::fork();
  if (child == 0) {
    const rlimit none{0, 0};
    ::setrlimit(RLIMIT_RTPRIO, &none);
    if (::getuid() == 0 && ::setuid(65534) != 0) ::_exit(3);
    config.priority = 50;
    ::_exit(probe_scheduler(config).refused() ? 0 : 1);
  }
  int status = 0;
  ::waitpid(child, &status, 0);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_EQ(WEXITSTATUS(status), 0) << "SCHED_FIFO 50 was not refused";
}

}  // namespace
}  // namespace jointd::app
