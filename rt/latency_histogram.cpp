#include <jointd/rt/latency_histogram.hpp>

#include <algorithm>
#include <bit>
#include <cmath>

namespace jointd::rt {

namespace {

constexpr std::uint64_t kLinearLimitUs = LatencyHistogram::kLinearBuckets;         // 4096 us = 2^12
constexpr int kLinearBits = std::bit_width(kLinearLimitUs) - 1;                    // 12
constexpr int kSubBucketBits = std::bit_width(LatencyHistogram::kSubBuckets) - 1;  // 4
static_assert(std::has_single_bit(kLinearLimitUs) &&
              std::has_single_bit(LatencyHistogram::kSubBuckets));

}  // namespace

std::size_t LatencyHistogram::bucket_of(std::chrono::nanoseconds latency) noexcept {
  const std::uint64_t us =
      latency.count() <= 0 ? 0 : static_cast<std::uint64_t>(latency.count()) / 1000;
  if (us < kLinearLimitUs) return static_cast<std::size_t>(us);
  // us in [2^(12+octave), 2^(13+octave)): the top 4 bits below the leading one pick the sub-bucket.
  const auto octave = static_cast<std::size_t>(std::bit_width(us) - 1 - kLinearBits);
  if (octave >= kOctaves) return kBucketCount - 1;
  const std::size_t sub = (us >> (octave + kLinearBits - kSubBucketBits)) & (kSubBuckets - 1);
  return kLinearBuckets + octave * kSubBuckets + sub;
}

std::chrono::nanoseconds LatencyHistogram::bucket_lower_edge(std::size_t bucket) noexcept {
  using std::chrono::microseconds;
  if (bucket < kLinearBuckets) return microseconds(bucket);
  const std::size_t octave = std::min((bucket - kLinearBuckets) / kSubBuckets, kOctaves);
  const std::size_t sub = bucket == kBucketCount - 1 ? 0 : (bucket - kLinearBuckets) % kSubBuckets;
  const std::uint64_t us = (kSubBuckets + sub) << (octave + kLinearBits - kSubBucketBits);
  return microseconds(static_cast<std::int64_t>(us));
}

void LatencyHistogram::record(std::chrono::nanoseconds latency) noexcept {
  std::atomic<std::uint64_t>& bucket = counts_[bucket_of(latency)];
  bucket.store(bucket.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
  if (latency.count() > max_ns_.load(std::memory_order_relaxed)) {
    max_ns_.store(latency.count(), std::memory_order_relaxed);
  }
}

LatencyHistogram::Snapshot LatencyHistogram::snapshot() const noexcept {
  Snapshot copy;
  for (std::size_t i = 0; i < kBucketCount; ++i) {
    copy.counts_[i] = counts_[i].load(std::memory_order_relaxed);
    copy.count_ += copy.counts_[i];
  }
  copy.max_ = std::chrono::nanoseconds(max_ns_.load(std::memory_order_relaxed));
  return copy;
}

std::chrono::nanoseconds LatencyHistogram::Snapshot::percentile(double fraction) const noexcept {
  if (count_ == 0) return std::chrono::nanoseconds(0);
  // The rank of the sample at `fraction`; the epsilon keeps 0.999 * 10000 from becoming 9991.
  const double exact = std::clamp(fraction, 0.0, 1.0) * static_cast<double>(count_);
  const auto rank = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(std::ceil(exact - 1e-9)));
  std::uint64_t cumulative = 0;
  for (std::size_t i = 0; i < kBucketCount; ++i) {
    cumulative += counts_[i];
    // A snapshot taken during a record() may see the sample's bucket but not yet its maximum.
    if (cumulative >= rank) return std::min(bucket_lower_edge(i), max_);
  }
  return max_;
}

LatencySummary LatencyHistogram::Snapshot::summary() const noexcept {
  return LatencySummary{count_, percentile(0.50), percentile(0.99), percentile(0.999), max_};
}

}  // namespace jointd::rt
