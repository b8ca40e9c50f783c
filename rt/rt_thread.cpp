#include <jointd/rt/rt_thread.hpp>
#include <jointd/rt/syscall_filter.hpp>

#include <alloca.h>
#include <sched.h>
#include <signal.h>
#include <sys/mman.h>
#include <sys/resource.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <stdexcept>
#include <system_error>

namespace jointd::rt {

namespace {

// Stack left untouched below the prefaulted part, for the frames the set-up itself needs.
constexpr std::size_t kStackReserve = 64 << 10;
constexpr std::size_t kThreadNameMax = 15;  // pthread_setname_np limit without the terminator

void settle(SetupStep& step, int error, const char* remedy) noexcept {
  step.status = error == 0 ? SetupStep::Status::kApplied : SetupStep::Status::kRefused;
  step.error = error;
  if (error != 0) step.remedy = remedy;
}

// Records the limit `resource` as it is now on a refused `step` (no allocation: this runs in the
// RT thread's set-up); warning() names it.
void note_limit(SetupStep& step, int resource, std::uint64_t needed, const char* setting) noexcept {
  rlimit limit{};
  if (!step.refused() || step.error == kSyscallFilterErrno || ::getrlimit(resource, &limit) != 0) {
    return;
  }
  step.limit = resource;
  step.limit_found = limit.rlim_cur;
  step.limit_needed = needed;
  step.unit_setting = setting;
}

std::string describe_limit(int resource, std::uint64_t value) {
  if (value == RLIM_INFINITY) return "unlimited";
  return std::to_string(value) + (resource == RLIMIT_MEMLOCK ? " bytes" : "");
}

int apply_affinity(const std::vector<int>& cpus) noexcept {
  cpu_set_t set;
  CPU_ZERO(&set);
  for (const int cpu : cpus) CPU_SET(static_cast<std::size_t>(cpu), &set);
  return pthread_setaffinity_np(pthread_self(), sizeof(set), &set);
}

int apply_scheduler(int priority) noexcept {
  sched_param param{};
  param.sched_priority = priority;
  return pthread_setschedparam(pthread_self(), SCHED_FIFO, &param);
}

// Bytes of this thread's stack below the caller's frame. glibc carves static TLS out of the
// thread's stack, so this can be far less than stack_size (a TSan build's TLS is ~800 KiB).
std::size_t stack_below_here() noexcept {
  pthread_attr_t attributes;
  if (pthread_getattr_np(pthread_self(), &attributes) != 0) return 0;
  void* low = nullptr;
  std::size_t size = 0;
  pthread_attr_getstack(&attributes, &low, &size);
  pthread_attr_destroy(&attributes);
  const char marker = 0;
  return static_cast<std::size_t>(&marker - static_cast<const char*>(low));
}

// Touch the stack pages the loop will use, so the first deep call on the RT path does not fault.
// Returns the bytes touched: at most `bytes`, and always kStackReserve short of the stack's end.
[[gnu::noinline]] std::size_t prefault_stack(std::size_t bytes) noexcept {
  const std::size_t available = stack_below_here();
  if (available <= kStackReserve) return 0;
  if (bytes > available - kStackReserve) bytes = available - kStackReserve;
  const auto page = static_cast<std::size_t>(sysconf(_SC_PAGESIZE));
  auto* region = static_cast<volatile unsigned char*>(alloca(bytes));
  for (std::size_t offset = 0; offset < bytes; offset += page) region[offset] = 0;
  return bytes;
}

std::string describe_cpus(const std::vector<int>& cpus) {
  std::string text = "CPU affinity {";
  for (std::size_t i = 0; i < cpus.size(); ++i) {
    if (i > 0) text += ",";
    text += std::to_string(cpus[i]);
  }
  return text + "}";
}

void validate(const RtThreadConfig& config) {
  if (config.prefault_stack + kStackReserve > config.stack_size) {
    throw std::invalid_argument("thread '" + config.name + "': prefault_stack (" +
                                std::to_string(config.prefault_stack) + " B) must leave " +
                                std::to_string(kStackReserve) + " B of stack_size (" +
                                std::to_string(config.stack_size) + " B)");
  }
  for (const int cpu : config.cpus) {
    if (cpu < 0 || cpu >= CPU_SETSIZE) {
      throw std::invalid_argument("thread '" + config.name + "': CPU " + std::to_string(cpu) +
                                  " is outside 0.." + std::to_string(CPU_SETSIZE - 1));
    }
  }
}

}  // namespace

std::string SetupStep::warning() const {
  std::string text = request + " refused: " + describe_errno(error) + " (";
  if (limit >= 0) {
    text += std::string(limit == RLIMIT_MEMLOCK ? "RLIMIT_MEMLOCK" : "RLIMIT_RTPRIO") + " is " +
            describe_limit(limit, limit_found) + ", the request needs " +
            describe_limit(limit, limit_needed);
    // systemd sets the unit's limits before it starts the daemon; one still short of the need
    // is one PID 1 could not raise.
    if (std::getenv("INVOCATION_ID") != nullptr && limit_found < limit_needed) {
      text += std::string(": under systemd this is the unit's ") + unit_setting +
              " not applied, which this system's PID 1 could not do (raising a hard limit needs "
              "CAP_SYS_RESOURCE, which a container's PID 1 lacks) or the unit does not set";
    }
    text += "; ";
  }
  return text + remedy + ")";
}

SetupStep lock_memory() {
  SetupStep step{.request = "mlockall(MCL_CURRENT|MCL_FUTURE)"};
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
  // The sanitizers intercept mlockall as a no-op that reports success; say so instead.
  settle(step, ENOSYS, "sanitizer builds cannot lock memory; run the release build for real time");
  return step;
#endif
  const int error = mlockall(MCL_CURRENT | MCL_FUTURE) == 0 ? 0 : errno;
  settle(step, error,
         error == kSyscallFilterErrno
             ? "allow mlockall (@memlock) in the unit's SystemCallFilter="
             : "grant CAP_IPC_LOCK or raise RLIMIT_MEMLOCK; systemd: LimitMEMLOCK=infinity");
  note_limit(step, RLIMIT_MEMLOCK, RLIM_INFINITY, "LimitMEMLOCK=infinity");
  return step;
}

std::vector<std::string> RtThreadReport::warnings() const {
  std::vector<std::string> lines;
  for (const SetupStep* step : {&scheduler, &affinity}) {
    if (step->refused()) lines.push_back(step->warning());
  }
  return lines;
}

RtThread::RtThread(const RtThreadConfig& config, Body body)
    : config_(config), body_(std::move(body)) {
  validate(config_);
  if (config_.priority != 0) {
    report_.scheduler.request = "SCHED_FIFO priority " + std::to_string(config_.priority);
  }
  if (!config_.cpus.empty()) report_.affinity.request = describe_cpus(config_.cpus);
  signal_stack_.resize(config_.signal_stack);

  pthread_attr_t attributes;
  pthread_attr_init(&attributes);
  int error = pthread_attr_setstacksize(&attributes, config_.stack_size);
  if (error == 0) error = pthread_create(&thread_, &attributes, &RtThread::trampoline, this);
  pthread_attr_destroy(&attributes);
  if (error != 0) {
    throw std::system_error(error, std::system_category(),
                            "cannot start thread '" + config_.name + "'");
  }
  joinable_ = true;
  set_up_.wait(false, std::memory_order_acquire);
}

RtThread::~RtThread() {
  request_stop();
  if (joinable_) pthread_join(thread_, nullptr);
}

void RtThread::join() {
  if (!joinable_) return;
  const int error = pthread_join(thread_, nullptr);
  if (error != 0) throw std::system_error(error, std::system_category(), "pthread_join");
  joinable_ = false;
}

void* RtThread::trampoline(void* self) noexcept {
  static_cast<RtThread*>(self)->set_up_and_run();
  return nullptr;
}

void RtThread::set_up_and_run() noexcept {
  if (!signal_stack_.empty()) {
    stack_t alternate{};
    alternate.ss_sp = signal_stack_.data();
    alternate.ss_size = signal_stack_.size();
    ::sigaltstack(&alternate, nullptr);
  }
  if (!config_.cpus.empty()) {
    settle(report_.affinity, apply_affinity(config_.cpus),
           "a CPU outside this process's cpuset; systemd: AllowedCPUs=");
  }
  if (config_.priority != 0) {
    const int error = apply_scheduler(config_.priority);
    settle(report_.scheduler, error,
           error == EINVAL ? "SCHED_FIFO priorities are 1..99"
           : error == kSyscallFilterErrno
               ? "allow sched_setscheduler (@resources) in the unit's SystemCallFilter="
               : "grant CAP_SYS_NICE or raise RLIMIT_RTPRIO; systemd: LimitRTPRIO=");
    if (error == EPERM) {
      note_limit(report_.scheduler, RLIMIT_RTPRIO, static_cast<std::uint64_t>(config_.priority),
                 "LimitRTPRIO=");
    }
  }
  char name[kThreadNameMax + 1] = {};
  std::snprintf(name, sizeof(name), "%s", config_.name.c_str());
  pthread_setname_np(pthread_self(), name);
  report_.stack_prefaulted = prefault_stack(config_.prefault_stack);

  set_up_.store(true, std::memory_order_release);
  set_up_.notify_one();

  try {
    body_(stop_.get_token());
  } catch (const std::exception& e) {
    std::snprintf(failure_.data(), failure_.size(), "%s", e.what());
  } catch (...) {
    std::snprintf(failure_.data(), failure_.size(), "%s", "unknown exception");
  }
  if (!signal_stack_.empty()) {
    stack_t disabled{};
    disabled.ss_flags = SS_DISABLE;
    ::sigaltstack(&disabled, nullptr);
  }
}

}  // namespace jointd::rt
