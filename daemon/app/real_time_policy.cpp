#include "app/real_time_policy.hpp"

#include <spdlog/spdlog.h>

namespace jointd::app {

bool accept_setup(const rt::SetupStep& step, bool drives_hardware) {
  if (!step.refused()) return true;
  if (drives_hardware) {
    spdlog::error("{}: the backend drives hardware, which needs it; not starting", step.warning());
    return false;
  }
  spdlog::warn("{}", step.warning());
  return true;
}

rt::SetupStep probe_scheduler(const rt::RtThreadConfig& config) {
  rt::RtThreadConfig probe = config;
  probe.name = config.name + "-probe";
  probe.cpus.clear();  // the affinity's refusal is the thread's own warning, not this question
  probe.prefault_stack = 0;
  rt::RtThread thread(probe, [](const std::stop_token&) {});
  thread.join();
  return thread.report().scheduler;
}

}  // namespace jointd::app
