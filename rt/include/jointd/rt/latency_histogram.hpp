// Wake-up latency histogram: recorded on the real-time thread, read anywhere.
//
// Buckets are 1 us wide from 0 to 4.096 ms (the range where a healthy loop lives, at the
// resolution cyclictest reports), then 16 buckets per doubling up to about 17 s (6 % resolution),
// then one overflow bucket. A percentile is reported as the lower edge of its bucket, i.e. the
// latency truncated to the bucket's resolution, as cyclictest's histogram does; the maximum is
// exact.
#pragma once

#include <array>
#include <atomic>
#include <chrono>
#include <cstddef>
#include <cstdint>

namespace jointd::rt {

struct LatencySummary {
  std::uint64_t count = 0;
  std::chrono::nanoseconds p50{0};
  std::chrono::nanoseconds p99{0};
  std::chrono::nanoseconds p999{0};
  std::chrono::nanoseconds max{0};
};

class LatencyHistogram {
 public:
  static constexpr std::size_t kLinearBuckets = 4096;  // 1 us each
  static constexpr std::size_t kSubBuckets = 16;       // per doubling above the linear range
  static constexpr std::size_t kOctaves = 12;          // 4.096 ms .. 16.8 s
  static constexpr std::size_t kBucketCount = kLinearBuckets + kOctaves * kSubBuckets + 1;
  using Counts = std::array<std::uint64_t, kBucketCount>;

  // A consistent-enough copy for computing percentiles off the RT thread.
  class Snapshot {
   public:
    std::uint64_t count() const noexcept { return count_; }
    std::chrono::nanoseconds max() const noexcept { return max_; }
    // The smallest bucket edge below which at least `fraction` (0, 1] of the samples lie.
    // Zero when there are no samples.
    std::chrono::nanoseconds percentile(double fraction) const noexcept;
    LatencySummary summary() const noexcept;

   private:
    friend class LatencyHistogram;
    Counts counts_{};
    std::uint64_t count_ = 0;
    std::chrono::nanoseconds max_{0};
  };

  // [RT] One writer thread. Negative latencies (none from a correct clock) count as zero.
  void record(std::chrono::nanoseconds latency) noexcept;

  // Any thread. Samples recorded concurrently may or may not be included.
  Snapshot snapshot() const noexcept;

  static std::size_t bucket_of(std::chrono::nanoseconds latency) noexcept;
  static std::chrono::nanoseconds bucket_lower_edge(std::size_t bucket) noexcept;

 private:
  // Single writer: plain load + store, no read-modify-write on the RT path.
  std::array<std::atomic<std::uint64_t>, kBucketCount> counts_{};
  std::atomic<std::int64_t> max_ns_{0};
};

}  // namespace jointd::rt
