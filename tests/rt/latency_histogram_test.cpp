#include <jointd/rt/latency_histogram.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <memory>

namespace jointd::rt {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;
using std::chrono::nanoseconds;
using H = LatencyHistogram;

TEST(LatencyHistogram, BucketsAreOneMicrosecondThenSixteenPerDoubling) {
  EXPECT_EQ(H::bucket_of(nanoseconds(-5)), 0u);
  EXPECT_EQ(H::bucket_of(nanoseconds(999)), 0u);
  EXPECT_EQ(H::bucket_of(nanoseconds(1000)), 1u);
  EXPECT_EQ(H::bucket_of(microseconds(4095) + nanoseconds(999)), 4095u);
  EXPECT_EQ(H::bucket_of(microseconds(4096)), 4096u);
  EXPECT_EQ(H::bucket_of(microseconds(4096 + 255)), 4096u);  // 256 us wide at 4 ms
  EXPECT_EQ(H::bucket_of(microseconds(4096 + 256)), 4097u);
  EXPECT_EQ(H::bucket_of(microseconds(8192)), 4096u + 16u);  // next doubling
  EXPECT_EQ(H::bucket_of(std::chrono::seconds(100)), H::kBucketCount - 1);
}

TEST(LatencyHistogram, EveryLatencyLiesInItsBucketsRange) {
  for (std::int64_t us = 0; us < (std::int64_t{1} << 24); us = us * 5 / 4 + 1) {
    const nanoseconds latency = microseconds(us) + nanoseconds(us % 1000);
    const std::size_t bucket = H::bucket_of(latency);
    ASSERT_LE(H::bucket_lower_edge(bucket), latency) << us << " us";
    ASSERT_LT(latency, H::bucket_lower_edge(bucket + 1)) << us << " us";
  }
}

TEST(LatencyHistogram, EmptyHistogramReportsZeros) {
  const auto histogram = std::make_unique<H>();
  const LatencySummary summary = histogram->snapshot().summary();
  EXPECT_EQ(summary.count, 0u);
  EXPECT_EQ(summary.p50, nanoseconds(0));
  EXPECT_EQ(summary.max, nanoseconds(0));
}

TEST(LatencyHistogram, PercentilesOfAUniformSpread) {
  const auto histogram = std::make_unique<H>();
  for (int us = 1; us <= 1000; ++us) histogram->record(microseconds(us) + nanoseconds(500));
  const LatencySummary summary = histogram->snapshot().summary();
  EXPECT_EQ(summary.count, 1000u);
  EXPECT_EQ(summary.p50, microseconds(500));
  EXPECT_EQ(summary.p99, microseconds(990));
  EXPECT_EQ(summary.p999, microseconds(999));
  EXPECT_EQ(summary.max, microseconds(1000) + nanoseconds(500));
}

TEST(LatencyHistogram, ARareLongTailShowsAboveTheNinetyNinthPercentile) {
  const auto histogram = std::make_unique<H>();
  for (int i = 0; i < 9990; ++i) histogram->record(microseconds(12));
  for (int i = 0; i < 10; ++i) histogram->record(milliseconds(5));
  const LatencyHistogram::Snapshot snapshot = histogram->snapshot();
  EXPECT_EQ(snapshot.percentile(0.50), microseconds(12));
  EXPECT_EQ(snapshot.percentile(0.99), microseconds(12));
  EXPECT_EQ(snapshot.percentile(0.999), microseconds(12));
  EXPECT_EQ(snapshot.percentile(0.9995), microseconds(4864)) << "5 ms in its 256 us bucket";
  EXPECT_EQ(snapshot.percentile(1.0), microseconds(4864));
  EXPECT_EQ(snapshot.max(), milliseconds(5));
}

}  // namespace
}  // namespace jointd::rt
