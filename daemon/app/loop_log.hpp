// The log lines of the loop's events, as the main thread drains them: a cycle's RMS, a joint's
// non-finite value and its return, the learning supervisor's and the guards' decisions with their
// figures.
#pragma once

#include <string>
#include <vector>

#include "core/control_loop.hpp"

namespace jointd::app {

void log_cycle(const core::CycleRecord& record, const std::vector<core::JointStack>& joints);
void log_joint_fault(const core::JointFaultEvent& event,
                     const std::vector<core::JointStack>& joints);
// `joint_names`: the loop's joints, in its order.
void log_supervisor_event(const core::SupervisorEvent& event,
                          const std::vector<std::string>& joint_names);

}  // namespace jointd::app
