// The operations the RT thread performs after activation allocate nothing: counted by the test
// binary's replacement operator new (tests/support).
#include "fake_time.hpp"

#include <jointd/controller_abi.h>
#include <allocation_counter.hpp>
#include <jointd/rt/latency_histogram.hpp>
#include <jointd/rt/loop_clock.hpp>
#include <jointd/rt/mailbox.hpp>
#include <jointd/rt/rt_thread.hpp>
#include <jointd/rt/seqlock.hpp>
#include <jointd/rt/spsc_ring.hpp>
#include <jointd/rt/triple_buffer.hpp>

#include <gtest/gtest.h>

#include <array>
#include <chrono>
#include <cstddef>
#include <memory>

namespace jointd::rt {
namespace {

using Params = std::array<double, JOINTD_MAX_PARAMS>;
using test::AllocationScope;

struct Record {
  std::uint64_t tick = 0;
  std::array<double, 6> fields{};
};

TEST(RtAllocations, TripleBufferAndSeqlockAllocateNothing) {
  TripleBuffer<Params> buffer(Params{});
  Seqlock<Acknowledgement> status;
  const AllocationScope scope;
  for (std::uint64_t tick = 1; tick <= 100; ++tick) {
    buffer.publish(Params{static_cast<double>(tick)});
    buffer.fetch();
    buffer.acknowledge(tick);
    status.store(buffer.acknowledged());
    EXPECT_EQ(status.load().tick, tick);
  }
  EXPECT_EQ(scope.count(), 0u);
}

TEST(RtAllocations, SpscRingAllocatesNothing) {
  auto ring = std::make_unique<SpscRing<Record, 256>>();
  const AllocationScope scope;
  std::uint64_t sum = 0;
  for (std::uint64_t tick = 0; tick < 1000; ++tick) {
    ring->try_push(Record{tick, {}});
    if (tick % 100 == 99) ring->drain([&](const Record& r) { sum += r.tick; });
  }
  Record out;
  while (ring->try_pop(out)) sum += out.tick;
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(sum, 999u * 1000u / 2u);
}

TEST(RtAllocations, MailboxAllocatesNothing) {
  Mailbox mailbox;
  std::array<std::byte, 64> payload{};
  const AllocationScope scope;
  for (std::uint64_t tick = 1; tick <= 100; ++tick) {
    const auto ticket = mailbox.try_post(Request{1, 2, payload});
    if (mailbox.pending() != nullptr) mailbox.complete(0, tick);
    EXPECT_TRUE(mailbox.try_collect(*ticket).has_value());
  }
  EXPECT_EQ(scope.count(), 0u);
}

TEST(RtAllocations, ClocksAndHistogramAllocateNothing) {
  test::FakeTime time(std::chrono::seconds(1));
  PeriodicClock periodic(std::chrono::milliseconds(4), time);
  PeriodicClock monotonic(std::chrono::microseconds(100));
  int advances = 0;
  LockstepClock lockstep(std::chrono::milliseconds(4), [&] { ++advances; });
  const AllocationScope scope;
  periodic.start();
  monotonic.start();
  lockstep.start();
  for (int i = 0; i < 50; ++i) {
    time.work(std::chrono::milliseconds(i % 10));  // overruns too
    periodic.wait_next_tick();
    monotonic.wait_next_tick();
    lockstep.wait_next_tick();
  }
  EXPECT_EQ(scope.count(), 0u);
  EXPECT_EQ(advances, 50);
  EXPECT_GT(periodic.counters().overruns, 0u);
}

// The whole RT side on an RtThread: after its set-up, the body allocates nothing.
TEST(RtAllocations, AnRtThreadBodyUsingEveryBlockAllocatesNothing) {
  TripleBuffer<Params> params(Params{});
  auto telemetry = std::make_unique<SpscRing<Record, 1024>>();
  Mailbox mailbox;
  PeriodicClock clock(std::chrono::microseconds(200));
  params.publish(Params{1.0});

  RtThread thread(RtThreadConfig{}, [&](const std::stop_token& stop) {
    test::count_allocations_on_this_thread();
    clock.start();
    std::uint64_t tick = 0;
    while (!stop.stop_requested() && tick < 200) {
      tick += clock.wait_next_tick();
      if (params.fetch()) params.acknowledge(tick);
      if (mailbox.pending() != nullptr) mailbox.complete(0, tick);
      telemetry->try_push(Record{tick, {params.current()[0]}});
    }
  });
  thread.join();
  EXPECT_EQ(test::allocations_on_marked_threads(), 0u);
  EXPECT_EQ(params.acknowledged().generation, 1u);
  EXPECT_GT(telemetry->size_approx(), 0u);
}

}  // namespace
}  // namespace jointd::rt
