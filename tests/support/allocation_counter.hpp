// Counts heap allocations made by the current thread while a scope is open. Linking
// jointd_test_support replaces the global operator new/delete of the test binary, so the count
// covers std containers, std::function, exceptions' payloads and anything else that allocates.
#pragma once

#include <cstddef>

namespace jointd::test {

class AllocationScope {
 public:
  AllocationScope();
  ~AllocationScope();
  AllocationScope(const AllocationScope&) = delete;
  AllocationScope& operator=(const AllocationScope&) = delete;

  // Allocations on this thread since the scope opened.
  std::size_t count() const;

 private:
  std::size_t start_;
  bool was_counting_;
};

// Allocations made so far by threads that called count_allocations_on_this_thread().
std::size_t allocations_on_marked_threads();
void count_allocations_on_this_thread();

}  // namespace jointd::test
