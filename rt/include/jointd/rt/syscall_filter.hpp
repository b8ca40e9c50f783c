// What a failed system call's errno says, knowing the unit's seccomp filter. jointd.service
// answers every call its SystemCallFilter= refuses with SystemCallErrorNumber=ECHRNG, an errno no
// call jointd, jointd-disarm or their libraries make returns otherwise: a refusal by the filter
// reads as that, naming the call, instead of an "Operation not permitted" that looks like a
// missing permission (docs/running.md).
#pragma once

#include <cerrno>
#include <string>

namespace jointd::rt {

inline constexpr int kSyscallFilterErrno = ECHRNG;

// strerror(error), or for kSyscallFilterErrno: "the unit's system call filter forbids it
// (SystemCallFilter=, which answers ECHRNG: SystemCallErrorNumber=)".
std::string describe_errno(int error);

}  // namespace jointd::rt
