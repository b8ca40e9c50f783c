// A histogram of durations: recorded on the real-time thread, read anywhere, in fixed memory.
//
// The layout is HdrHistogram's log-linear one: buckets one unit wide from 0 to 2^LinearBits units,
// then 2^SubBucketBits buckets per doubling for `Octaves` doublings (a resolution of
// 1/2^SubBucketBits of the value), then one overflow bucket. A percentile is reported as the lower
// edge of its bucket, i.e. the duration truncated to the bucket's resolution (as cyclictest's
// histogram does); the maximum is exact.
//
// Recording is two relaxed loads and stores, no read-modify-write and no lock: one writer thread.
// A reader copies the buckets (snapshot()); samples recorded meanwhile may or may not be in it.
#pragma once

#include <algorithm>
#include <array>
#include <atomic>
#include <bit>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <cstdint>

namespace jointd::rt {

struct HistogramSummary {
  std::uint64_t count = 0;
  std::chrono::nanoseconds p50{0};
  std::chrono::nanoseconds p99{0};
  std::chrono::nanoseconds p999{0};
  std::chrono::nanoseconds max{0};
};

template <std::int64_t UnitNs, unsigned LinearBits, unsigned SubBucketBits, unsigned Octaves>
requires(UnitNs > 0 && SubBucketBits <= LinearBits &&
         LinearBits + Octaves < 63) class LogLinearHistogram {
 public:
  static constexpr std::size_t kLinearBuckets = std::size_t{1} << LinearBits;  // a unit each
  static constexpr std::size_t kSubBuckets = std::size_t{1} << SubBucketBits;  // per doubling
  static constexpr std::size_t kOctaves = Octaves;
  static constexpr std::size_t kBucketCount = kLinearBuckets + kOctaves * kSubBuckets + 1;
  using Counts = std::array<std::uint64_t, kBucketCount>;

  // A consistent-enough copy for computing percentiles off the RT thread.
  class Snapshot {
   public:
    std::uint64_t count() const noexcept { return count_; }
    std::chrono::nanoseconds max() const noexcept { return max_; }
    std::uint64_t bucket(std::size_t index) const noexcept { return counts_[index]; }
    // The smallest bucket edge below which at least `fraction` (0, 1] of the samples lie.
    // Zero when there are no samples.
    std::chrono::nanoseconds percentile(double fraction) const noexcept {
      if (count_ == 0) return std::chrono::nanoseconds(0);
      // The rank of the sample at `fraction`; the epsilon keeps 0.999 * 10000 from being 9991.
      const double exact = std::clamp(fraction, 0.0, 1.0) * static_cast<double>(count_);
      const auto rank =
          std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(exact - 1e-9)));
      std::uint64_t cumulative = 0;
      for (std::size_t i = 0; i < kBucketCount; ++i) {
        cumulative += counts_[i];
        // A snapshot taken during a record() may see the sample's bucket but not yet its maximum.
        if (cumulative >= rank) return std::min(bucket_lower_edge(i), max_);
      }
      return max_;
    }
    HistogramSummary summary() const noexcept {
      return HistogramSummary{count_, percentile(0.50), percentile(0.99), percentile(0.999), max_};
    }

   private:
    friend class LogLinearHistogram;
    Counts counts_{};
    std::uint64_t count_ = 0;
    std::chrono::nanoseconds max_{0};
  };

  // [RT] One writer thread. Negative durations (none from a correct clock) count as zero.
  void record(std::chrono::nanoseconds duration) noexcept {
    std::atomic<std::uint64_t>& bucket = counts_[bucket_of(duration)];
    bucket.store(bucket.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    if (duration.count() > max_ns_.load(std::memory_order_relaxed)) {
      max_ns_.store(duration.count(), std::memory_order_relaxed);
    }
  }

  // Any thread.
  Snapshot snapshot() const noexcept {
    Snapshot copy;
    for (std::size_t i = 0; i < kBucketCount; ++i) {
      copy.counts_[i] = counts_[i].load(std::memory_order_relaxed);
      copy.count_ += copy.counts_[i];
    }
    copy.max_ = std::chrono::nanoseconds(max_ns_.load(std::memory_order_relaxed));
    return copy;
  }

  static constexpr std::size_t bucket_of(std::chrono::nanoseconds duration) noexcept {
    const std::uint64_t units =
        duration.count() <= 0 ? 0 : static_cast<std::uint64_t>(duration.count()) / UnitNs;
    if (units < kLinearBuckets) return static_cast<std::size_t>(units);
    // units in [2^(L+octave), 2^(L+octave+1)): the S bits below the leading one pick the bucket.
    const auto octave = static_cast<std::size_t>(std::bit_width(units) - 1 - LinearBits);
    if (octave >= kOctaves) return kBucketCount - 1;
    const std::size_t sub = (units >> (octave + LinearBits - SubBucketBits)) & (kSubBuckets - 1);
    return kLinearBuckets + octave * kSubBuckets + sub;
  }

  static constexpr std::chrono::nanoseconds bucket_lower_edge(std::size_t bucket) noexcept {
    if (bucket < kLinearBuckets) return units(bucket);
    const std::size_t octave = std::min((bucket - kLinearBuckets) / kSubBuckets, kOctaves);
    const std::size_t sub =
        bucket == kBucketCount - 1 ? 0 : (bucket - kLinearBuckets) % kSubBuckets;
    return units((kSubBuckets + sub) << (octave + LinearBits - SubBucketBits));
  }

 private:
  static constexpr std::chrono::nanoseconds units(std::uint64_t count) noexcept {
    return std::chrono::nanoseconds(static_cast<std::int64_t>(count) * UnitNs);
  }

  // Single writer: plain load + store, no read-modify-write on the RT path.
  std::array<std::atomic<std::uint64_t>, kBucketCount> counts_{};
  std::atomic<std::int64_t> max_ns_{0};
};

}  // namespace jointd::rt
