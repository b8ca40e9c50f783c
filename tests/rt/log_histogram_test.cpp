// The log-linear duration histogram by itself, in the nanosecond layout the loop's stage timing
// uses (1 ns buckets to 16 ns, then 16 a doubling): every duration lies in its bucket, the
// truncation stays within a sixteenth, the percentiles pick the right ranks, and a reader
// copying the buckets while the writer records sees a consistent-enough count.
#include <jointd/rt/log_histogram.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <memory>
#include <thread>

namespace jointd::rt {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;
using std::chrono::nanoseconds;
using H = LogLinearHistogram<1, 4, 4, 32>;

TEST(LogHistogram, NanosecondBucketsThenSixteenPerDoubling) {
  EXPECT_EQ(H::kBucketCount, 16u + 32u * 16u + 1u);
  EXPECT_EQ(H::bucket_of(nanoseconds(-3)), 0u);
  EXPECT_EQ(H::bucket_of(nanoseconds(15)), 15u);
  EXPECT_EQ(H::bucket_of(nanoseconds(16)), 16u);  // the first doubling is still 1 ns wide
  EXPECT_EQ(H::bucket_of(nanoseconds(31)), 31u);
  EXPECT_EQ(H::bucket_of(nanoseconds(32)), 32u);  // then 2 ns wide
  EXPECT_EQ(H::bucket_of(nanoseconds(33)), 32u);
  EXPECT_EQ(H::bucket_lower_edge(33), nanoseconds(34));
  EXPECT_EQ(H::bucket_of(nanoseconds(std::int64_t{1} << 36)),
            H::kBucketCount - 1);  // 68.7 s: overflow
  EXPECT_EQ(H::bucket_of(nanoseconds((std::int64_t{1} << 36) - 1)), H::kBucketCount - 2);
}

TEST(LogHistogram, EveryDurationLiesInItsBucketWithinASixteenth) {
  for (std::int64_t ns = 0; ns < (std::int64_t{1} << 36); ns = ns * 9 / 8 + 1) {
    const std::size_t bucket = H::bucket_of(nanoseconds(ns));
    const nanoseconds edge = H::bucket_lower_edge(bucket);
    ASSERT_LE(edge, nanoseconds(ns)) << ns << " ns";
    ASSERT_LT(nanoseconds(ns), H::bucket_lower_edge(bucket + 1)) << ns << " ns";
    ASSERT_LE(static_cast<double>(ns - edge.count()), static_cast<double>(ns) / 16.0)
        << ns << " ns";
  }
}

TEST(LogHistogram, PercentilesAreTheBucketsOfTheirRanks) {
  const auto histogram = std::make_unique<H>();
  // 900 samples at 50 ns, 90 at 2 us, 10 at 3 ms: p50 in the first group, p99 at its edge.
  for (int i = 0; i < 900; ++i) histogram->record(nanoseconds(50));
  for (int i = 0; i < 90; ++i) histogram->record(microseconds(2));
  for (int i = 0; i < 10; ++i) histogram->record(milliseconds(3) + nanoseconds(7));
  const HistogramSummary summary = histogram->snapshot().summary();
  EXPECT_EQ(summary.count, 1000u);
  EXPECT_EQ(summary.p50, nanoseconds(50));  // 50 ns is the lower edge of its 2 ns bucket
  EXPECT_EQ(summary.p99, nanoseconds(1984)) << "2000 ns truncated to its 64 ns bucket";
  EXPECT_EQ(summary.p999, H::bucket_lower_edge(H::bucket_of(milliseconds(3))));
  EXPECT_EQ(summary.max, milliseconds(3) + nanoseconds(7)) << "the maximum is exact";
}

TEST(LogHistogram, EmptyReportsZerosAndOneSampleIsEveryPercentile) {
  const auto histogram = std::make_unique<H>();
  EXPECT_EQ(histogram->snapshot().summary().count, 0u);
  EXPECT_EQ(histogram->snapshot().percentile(0.99), nanoseconds(0));
  histogram->record(nanoseconds(1234));
  const H::Snapshot one = histogram->snapshot();
  EXPECT_EQ(one.percentile(0.01), H::bucket_lower_edge(H::bucket_of(nanoseconds(1234))));
  EXPECT_EQ(one.percentile(1.0), one.percentile(0.01));
  EXPECT_EQ(one.max(), nanoseconds(1234));
}

// A reader copying while the one writer records: a snapshot's count never goes back, and its
// percentiles never exceed its maximum (which the writer may not have raised yet).
TEST(LogHistogram, AReaderCopiesWhileTheWriterRecords) {
  const auto histogram = std::make_unique<H>();
  std::atomic<std::uint64_t> recorded{0};
  constexpr std::uint64_t kSamples = 200000;
  std::thread writer([&] {
    for (std::uint64_t i = 0; i < kSamples; ++i) {
      histogram->record(nanoseconds(static_cast<std::int64_t>(i % 5000)));
      recorded.store(i + 1, std::memory_order_release);
    }
  });
  std::uint64_t last = 0;
  while (recorded.load(std::memory_order_acquire) < kSamples) {
    const H::Snapshot snapshot = histogram->snapshot();
    ASSERT_GE(snapshot.count(), last);
    ASSERT_LE(snapshot.count(), kSamples);
    ASSERT_LE(snapshot.percentile(0.99), snapshot.max());
    last = snapshot.count();
  }
  writer.join();
  EXPECT_EQ(histogram->snapshot().count(), kSamples);
  EXPECT_EQ(histogram->snapshot().max(), nanoseconds(4999));
}

}  // namespace
}  // namespace jointd::rt
