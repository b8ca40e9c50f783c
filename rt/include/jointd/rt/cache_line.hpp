// The cache-line size that separates data written by different threads (x86-64 and most ARM64).
// std::hardware_destructive_interference_size would do, but GCC warns that its value may differ
// between compilations, and these layouts are fixed.
#pragma once

#include <cstddef>

namespace jointd::rt {

inline constexpr std::size_t kCacheLineSize = 64;

}  // namespace jointd::rt
