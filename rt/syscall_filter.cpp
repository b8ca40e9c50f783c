#include <jointd/rt/syscall_filter.hpp>

#include <cstring>

namespace jointd::rt {

std::string describe_errno(int error) {
  if (error == kSyscallFilterErrno) {
    return "the unit's system call filter forbids it (SystemCallFilter=, which answers ECHRNG: "
           "SystemCallErrorNumber=)";
  }
  return std::strerror(error);
}

}  // namespace jointd::rt
