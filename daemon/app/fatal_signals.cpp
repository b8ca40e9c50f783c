#include "app/fatal_signals.hpp"

#include <signal.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace jointd::app {

namespace {

constexpr std::array kFatalSignals{SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT};

std::atomic<hal::Backend*> g_backend{nullptr};
// What emergency_stop did, said after it: disarm frames only where a bus carries them.
const char* g_stopped = "";
std::array<struct sigaction, kFatalSignals.size()> g_previous{};
// The handler's own stack for the main thread, so a stack overflow there still stops the drives.
std::vector<char> g_alternate_stack;
static_assert(std::atomic<hal::Backend*>::is_always_lock_free);

void say(const char* text) noexcept {
  const ssize_t ignored = ::write(STDERR_FILENO, text, std::strlen(text));
  (void)ignored;
}

void on_fatal_signal(int signal) noexcept {
  const int saved_errno = errno;
  // Once: a second fault while stopping (or in another thread) finds the pointer gone.
  if (hal::Backend* backend = g_backend.exchange(nullptr)) {
    backend->emergency_stop();
    say("jointd: fatal signal ");
    say(sigabbrev_np(signal));
    say(g_stopped);
  }
  errno = saved_errno;
  // SA_RESETHAND restored the default action: raised again it takes effect when this returns (a
  // fault re-executes its instruction and dies of it the same way).
  ::raise(signal);
}

[[noreturn]] void on_terminate() noexcept {
  if (const std::exception_ptr uncaught = std::current_exception()) {
    try {
      std::rethrow_exception(uncaught);
    } catch (const std::exception& e) {
      std::fprintf(stderr, "jointd: uncaught exception: %s\n", e.what());
    } catch (...) {
      std::fputs("jointd: uncaught exception of unknown type\n", stderr);
    }
  }
  std::abort();  // SIGABRT: the handler above stops the drives
}

}  // namespace

std::size_t signal_stack_bytes() noexcept {
  return std::max<std::size_t>(SIGSTKSZ, 64 * 1024);
}

FatalSignalGuard::FatalSignalGuard(hal::Backend& backend) {
  g_alternate_stack.resize(signal_stack_bytes());
  stack_t alternate{};
  alternate.ss_sp = g_alternate_stack.data();
  alternate.ss_size = g_alternate_stack.size();
  ::sigaltstack(&alternate, nullptr);
  g_stopped = backend.drives_hardware() ? ": drives stopped (emergency disarm frames sent)\n"
                                        : ": stopped (no drives to disarm)\n";
  g_backend.store(&backend);
  struct sigaction action {};
  action.sa_handler = on_fatal_signal;
  action.sa_flags = SA_RESETHAND | SA_ONSTACK;
  sigemptyset(&action.sa_mask);
  for (std::size_t i = 0; i < kFatalSignals.size(); ++i) {
    ::sigaction(kFatalSignals[i], &action, &g_previous[i]);
  }
  previous_terminate_ = std::set_terminate(on_terminate);
}

FatalSignalGuard::~FatalSignalGuard() {
  std::set_terminate(previous_terminate_);
  for (std::size_t i = 0; i < kFatalSignals.size(); ++i) {
    ::sigaction(kFatalSignals[i], &g_previous[i], nullptr);
  }
  g_backend.store(nullptr);
  stack_t disabled{};
  disabled.ss_flags = SS_DISABLE;
  ::sigaltstack(&disabled, nullptr);
}

}  // namespace jointd::app
