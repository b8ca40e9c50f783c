// What a refused real-time set-up means for a run. On a backend that drives hardware, a loop
// without SCHED_FIFO or locked memory misses deadlines under load and the boards' watchdogs trip
// mid-motion: an error, and the run ends before anything is armed. In simulation the same
// refusal (a container, a developer's machine) is a warning and the run goes on.
#pragma once

#include <jointd/rt/rt_thread.hpp>

namespace jointd::app {

// Logs a refused `step`: true when the run may go on (no refusal, or a warning in simulation),
// false after logging the error on hardware.
bool accept_setup(const rt::SetupStep& step, bool drives_hardware);

// The scheduler `config` asks for, tried on a thread of its own that does nothing: the RT
// thread's body starts as soon as its set-up ends, so a refusal that must stop the run is found
// before it starts.
rt::SetupStep probe_scheduler(const rt::RtThreadConfig& config);

}  // namespace jointd::app
