#include "fake_time.hpp"

#include <jointd/rt/loop_clock.hpp>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdint>

namespace jointd::rt {
namespace {

using std::chrono::microseconds;
using std::chrono::milliseconds;
using std::chrono::nanoseconds;
using test::FakeTime;

constexpr milliseconds kPeriod{4};  // the 250 Hz joint loop
constexpr milliseconds kOrigin{1000};

// Ticks are at kOrigin + k * kPeriod; this is k for the current fake time minus wake latency.
std::int64_t periods_since_origin(nanoseconds t) {
  return (t - kOrigin) / kPeriod;
}

TEST(PeriodicClock, OnTimeIterationsAdvanceOnePeriodEach) {
  FakeTime time(kOrigin);
  time.wake_latency = microseconds(30);
  PeriodicClock clock(kPeriod, time);
  clock.start();
  for (int k = 1; k <= 5; ++k) {
    time.work(milliseconds(1));
    EXPECT_EQ(clock.wait_next_tick(), 1u);
    EXPECT_EQ(time.now(), kOrigin + k * kPeriod + microseconds(30));
  }
  const ClockCounters counters = clock.counters();
  EXPECT_EQ(counters.ticks, 5u);
  EXPECT_EQ(counters.overruns, 0u);
  EXPECT_EQ(counters.missed_periods, 0u);
  const LatencySummary latency = clock.latency().snapshot().summary();
  EXPECT_EQ(latency.count, 5u);
  EXPECT_EQ(latency.p50, microseconds(30));
  EXPECT_EQ(latency.max, microseconds(30));
}

TEST(PeriodicClock, AnOverrunSkipsTheMissedDeadlinesAndKeepsThePhase) {
  FakeTime time(kOrigin);
  PeriodicClock clock(kPeriod, time);
  clock.start();
  ASSERT_EQ(clock.wait_next_tick(), 1u);  // tick 1 at origin + 4 ms

  time.work(milliseconds(9));  // until origin + 13 ms: deadlines 8 and 12 ms are gone
  EXPECT_EQ(clock.wait_next_tick(), 3u);
  EXPECT_EQ(time.now(), kOrigin + 4 * kPeriod);
  EXPECT_EQ((time.now() - kOrigin) % kPeriod, nanoseconds(0)) << "still on the period grid";

  time.work(milliseconds(1));
  EXPECT_EQ(clock.wait_next_tick(), 1u);
  EXPECT_EQ(periods_since_origin(time.now()), 5);

  const ClockCounters counters = clock.counters();
  EXPECT_EQ(counters.ticks, 3u);
  EXPECT_EQ(counters.overruns, 1u);
  EXPECT_EQ(counters.missed_periods, 2u);
  EXPECT_EQ(counters.ticks + counters.missed_periods,
            static_cast<std::uint64_t>(periods_since_origin(time.now())));
}

TEST(PeriodicClock, FinishingExactlyAtTheDeadlineIsNoOverrun) {
  FakeTime time(kOrigin);
  PeriodicClock clock(kPeriod, time);
  clock.start();
  time.work(kPeriod);
  EXPECT_EQ(clock.wait_next_tick(), 1u);
  time.work(kPeriod + nanoseconds(1));
  EXPECT_EQ(clock.wait_next_tick(), 2u);
  EXPECT_EQ(clock.counters().overruns, 1u);
  EXPECT_EQ(clock.counters().missed_periods, 1u);
}

TEST(PeriodicClock, AWakeUpLaterThanAPeriodCountsAsAnOverrunAtTheNextTick) {
  FakeTime time(kOrigin);
  PeriodicClock clock(kPeriod, time);
  clock.start();
  time.wake_latency = milliseconds(5);  // the scheduler held the thread past the next deadline
  EXPECT_EQ(clock.wait_next_tick(), 1u);
  EXPECT_EQ(clock.latency().snapshot().max(), milliseconds(5));
  time.wake_latency = nanoseconds(0);
  EXPECT_EQ(clock.wait_next_tick(), 2u);
  EXPECT_EQ(periods_since_origin(time.now()), 3);
}

TEST(PeriodicClock, ALongStallIsOneOverrunOfManyPeriods) {
  FakeTime time(kOrigin);
  PeriodicClock clock(kPeriod, time);
  clock.start();
  time.work(std::chrono::seconds(1) + microseconds(100));  // 250 periods and a bit
  EXPECT_EQ(clock.wait_next_tick(), 251u);
  EXPECT_EQ(clock.counters().overruns, 1u);
  EXPECT_EQ(clock.counters().missed_periods, 250u);
  EXPECT_EQ(time.sleeps, 1) << "no burst of catch-up ticks";
}

TEST(PeriodicClock, RunsOnTheMonotonicClock) {
  PeriodicClock clock(milliseconds(1));
  clock.start();
  std::uint64_t periods = 0;
  for (int i = 0; i < 10; ++i) periods += clock.wait_next_tick();
  const ClockCounters counters = clock.counters();
  EXPECT_EQ(counters.ticks, 10u);
  EXPECT_EQ(periods, counters.ticks + counters.missed_periods);
  EXPECT_EQ(clock.latency().snapshot().count(), 10u);
  EXPECT_GE(clock.latency().snapshot().max(), nanoseconds(0));
}

TEST(LockstepClock, AdvancesTheSimulationInsteadOfSleeping) {
  int advances = 0;
  LockstepClock clock(kPeriod, [&] { ++advances; });
  clock.start();
  for (int i = 0; i < 7; ++i) EXPECT_EQ(clock.wait_next_tick(), 1u);
  EXPECT_EQ(advances, 7);
  EXPECT_EQ(clock.period(), kPeriod);
  EXPECT_EQ(clock.counters().ticks, 7u);
  EXPECT_EQ(clock.counters().overruns, 0u);
  const LatencySummary latency = clock.latency().snapshot().summary();
  EXPECT_EQ(latency.count, 7u);
  EXPECT_EQ(latency.max, nanoseconds(0));
}

// The loop is written once against LoopClock; both clocks drive it the same way.
std::uint64_t run_loop(LoopClock& clock, int ticks) {
  std::uint64_t elapsed = 0;
  clock.start();
  for (int i = 0; i < ticks; ++i) elapsed += clock.wait_next_tick();
  return elapsed;
}

TEST(LoopClock, OneLoopBodyServesBothClocks) {
  FakeTime time(kOrigin);
  PeriodicClock periodic(kPeriod, time);
  int advances = 0;
  LockstepClock lockstep(kPeriod, [&] { ++advances; });
  EXPECT_EQ(run_loop(periodic, 20), 20u);
  EXPECT_EQ(run_loop(lockstep, 20), 20u);
  EXPECT_EQ(advances, 20);
}

}  // namespace
}  // namespace jointd::rt
