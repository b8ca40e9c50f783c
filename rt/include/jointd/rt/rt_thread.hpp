// Real-time thread and process set-up. Where the system refuses SCHED_FIFO, an affinity or
// mlockall (EPERM in a container, no CAP_SYS_NICE / LimitRTPRIO, a CPU outside the cpuset), the
// refusal is reported, not thrown: the daemon warns loudly and runs on at normal priority.
#pragma once

#include <pthread.h>
#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <stop_token>
#include <string>
#include <string_view>
#include <vector>

namespace jointd::rt {

// One step of the set-up and how it went.
struct SetupStep {
  enum class Status : unsigned char { kNotRequested, kApplied, kRefused };

  std::string request;  // what was asked, e.g. "SCHED_FIFO priority 80"
  Status status = Status::kNotRequested;
  int error = 0;            // errno when refused
  const char* remedy = "";  // what an operator can do about the refusal
  // The resource limit the refusal comes from, as the process had it when refused: RLIMIT_RTPRIO
  // for SCHED_FIFO, RLIMIT_MEMLOCK for mlockall; none (-1) for a refusal that is not a limit's.
  int limit = -1;
  std::uint64_t limit_found = 0;   // its soft value (RLIM_INFINITY: unlimited)
  std::uint64_t limit_needed = 0;  // what the request needs of it (RLIM_INFINITY: unlimited)
  const char* unit_setting = "";   // the unit's setting that raises it, "LimitRTPRIO="

  bool refused() const noexcept { return status == Status::kRefused; }
  // "SCHED_FIFO priority 80 refused: Operation not permitted (RLIMIT_RTPRIO is 0, the request
  // needs 80; grant CAP_SYS_NICE or ...)". Under systemd (INVOCATION_ID set) a limit below the
  // need is the unit's setting not applied, which it says.
  std::string warning() const;
};

// mlockall(MCL_CURRENT | MCL_FUTURE): every page mapped now or later stays resident, so neither
// the RT threads' stacks nor the memory they were handed take page faults. Call once, at start-up,
// before the buffers the RT threads use are allocated.
SetupStep lock_memory();

struct RtThreadConfig {
  std::string name = "jointd-rt";          // shows in top/ps; cut to 15 characters
  int priority = 0;                        // SCHED_FIFO 1..99; 0 keeps the normal scheduler
  std::vector<int> cpus;                   // CPU affinity; empty keeps the inherited mask
  std::size_t stack_size = 1 << 20;        // bytes
  std::size_t prefault_stack = 256 << 10;  // bytes touched before the body runs
  // An alternate stack of this many bytes for signal handlers that ask for one (SA_ONSTACK), so
  // a stack overflow in the body still runs them; 0: none.
  std::size_t signal_stack = 0;
};

struct RtThreadReport {
  SetupStep scheduler;
  SetupStep affinity;
  // Less than prefault_stack asked for when thread-local storage takes much of the stack.
  std::size_t stack_prefaulted = 0;

  bool real_time() const noexcept { return scheduler.status == SetupStep::Status::kApplied; }
  // One line per refused step; empty when everything asked for was applied.
  std::vector<std::string> warnings() const;
};

// A thread that applies its configuration to itself, then runs `body` with a stop token. The
// constructor returns once the set-up is done, so report() is final when the daemon logs it.
// An exception escaping `body` ends the thread, not the process; failure() tells.
class RtThread {
 public:
  using Body = std::function<void(const std::stop_token&)>;

  // Throws std::invalid_argument for an inconsistent config and std::system_error when the
  // thread cannot be created at all.
  RtThread(const RtThreadConfig& config, Body body);
  ~RtThread();  // request_stop() and join()
  RtThread(const RtThread&) = delete;
  RtThread& operator=(const RtThread&) = delete;

  const RtThreadReport& report() const noexcept { return report_; }
  void request_stop() noexcept { stop_.request_stop(); }
  void join();
  // After join(): the what() of an exception that escaped the body, or "".
  std::string_view failure() const noexcept { return failure_.data(); }

 private:
  static void* trampoline(void* self) noexcept;
  void set_up_and_run() noexcept;

  RtThreadConfig config_;
  Body body_;
  std::stop_source stop_;
  RtThreadReport report_;
  std::atomic<bool> set_up_{false};
  std::array<char, 256> failure_{};  // fixed, so recording a failure cannot fail
  std::vector<char> signal_stack_;   // config_.signal_stack bytes, made before the thread starts
  pthread_t thread_{};
  bool joinable_ = false;
};

}  // namespace jointd::rt
