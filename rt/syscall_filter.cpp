#include <jointd/rt/syscall_filter.hpp>

#include <cstring>

namespace jointd::rt {

std::string describe_errno(int error) {
  if (error == kSyscallFilterErrno) {
    return "refused by the unit's system call filter (SystemCallFilter=; errno ECHRNG, "
           "SystemCallErrorNumber=): the call must be allowed there";
  }
  return std::strerror(error);
}

}  // namespace jointd::rt
