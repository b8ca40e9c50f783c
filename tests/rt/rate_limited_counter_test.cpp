#include <jointd/rt/rate_limited_counter.hpp>

#include <gtest/gtest.h>

#include <chrono>

namespace jointd::rt {
namespace {

using std::chrono::seconds;
using Clock = RateLimitedCounter::Clock;

TEST(RateLimitedCounter, ReportsIncreasesAtMostOncePerInterval) {
  const Clock::time_point t0{};
  RateLimitedCounter overruns(seconds(5), t0);

  EXPECT_FALSE(overruns.poll(0, t0 + seconds(10))) << "nothing happened";
  // 10 s after start without a report, the first increase is reported at once.
  auto report = overruns.poll(3, t0 + seconds(10));
  ASSERT_TRUE(report);
  EXPECT_EQ(report->increase, 3u);
  EXPECT_EQ(report->total, 3u);
  EXPECT_EQ(report->window, seconds(10));

  EXPECT_FALSE(overruns.poll(5, t0 + seconds(11))) << "too soon";
  EXPECT_FALSE(overruns.poll(9, t0 + seconds(14))) << "too soon";
  report = overruns.poll(9, t0 + seconds(15));
  ASSERT_TRUE(report);
  EXPECT_EQ(report->increase, 6u) << "the suppressed increases add up";
  EXPECT_EQ(report->total, 9u);
  EXPECT_EQ(report->window, seconds(5));

  EXPECT_FALSE(overruns.poll(9, t0 + seconds(60))) << "no new overruns, no report";
}

}  // namespace
}  // namespace jointd::rt
