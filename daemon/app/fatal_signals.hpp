// The daemon's last word when it dies by a fault: while a FatalSignalGuard lives, SIGSEGV,
// SIGBUS, SIGFPE, SIGILL and SIGABRT — and an uncaught exception, which std::terminate turns into
// SIGABRT — stop the drives through Backend::emergency_stop() (the socketcan backend writes its
// pre-built disarm frames on the open CAN socket), then the process dies of the signal's default
// action, core dump and exit status as without the guard. One layer of three (docs/running.md):
// the boards' watchdogs stop them anyway, and the unit's ExecStopPost runs jointd-disarm.
//
// The handler is async-signal-safe: an atomic pointer, the backend's emergency_stop, write(2).
// Handlers are the process's: one guard at a time. They run on an alternate stack, so a stack
// overflow still reaches them: the guard gives the constructing thread one; other threads that
// may overflow take one of signal_stack_bytes() (rt::RtThreadConfig::signal_stack).
#pragma once

#include <jointd/hal/backend.hpp>

#include <cstddef>
#include <exception>

namespace jointd::app {

std::size_t signal_stack_bytes() noexcept;

class FatalSignalGuard {
 public:
  explicit FatalSignalGuard(hal::Backend& backend);
  ~FatalSignalGuard();  // the handlers and terminate handler from before
  FatalSignalGuard(const FatalSignalGuard&) = delete;
  FatalSignalGuard& operator=(const FatalSignalGuard&) = delete;

 private:
  std::terminate_handler previous_terminate_;
};

}  // namespace jointd::app
