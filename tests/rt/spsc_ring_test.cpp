#include <jointd/rt/spsc_ring.hpp>

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <memory>
#include <thread>
#include <vector>

namespace jointd::rt {
namespace {

// A telemetry-like record whose fields are tied to its serial, so a torn copy shows.
struct Record {
  std::uint64_t serial = 0;
  std::array<double, 6> fields{};
};

Record make_record(std::uint64_t serial) {
  Record r{serial, {}};
  for (std::size_t i = 0; i < r.fields.size(); ++i) r.fields[i] = static_cast<double>(serial + i);
  return r;
}

bool is_complete(const Record& r) {
  for (std::size_t i = 0; i < r.fields.size(); ++i) {
    if (r.fields[i] != static_cast<double>(r.serial + i)) return false;
  }
  return true;
}

using Ring = SpscRing<Record, 64>;

TEST(SpscRing, HoldsExactlyCapacityItemsInOrder) {
  auto ring = std::make_unique<Ring>();
  for (std::uint64_t i = 0; i < Ring::capacity(); ++i) ASSERT_TRUE(ring->try_push(make_record(i)));
  EXPECT_FALSE(ring->try_push(make_record(999)));
  EXPECT_EQ(ring->size_approx(), Ring::capacity());

  Record out;
  ASSERT_TRUE(ring->try_pop(out));
  EXPECT_EQ(out.serial, 0u);
  EXPECT_TRUE(ring->try_push(make_record(64))) << "a freed slot is usable again";
  for (std::uint64_t expected = 1; expected <= 64; ++expected) {
    ASSERT_TRUE(ring->try_pop(out));
    EXPECT_EQ(out.serial, expected);
  }
  EXPECT_FALSE(ring->try_pop(out));
  EXPECT_EQ(ring->size_approx(), 0u);
}

TEST(SpscRing, CountsEveryPushRefusedWhileFull) {
  auto ring = std::make_unique<Ring>();
  std::uint64_t drops = 0;
  for (std::uint64_t i = 0; i < Ring::capacity() + 10; ++i) {
    if (!ring->try_push(make_record(i))) ++drops;
  }
  EXPECT_EQ(drops, 10u);
  EXPECT_EQ(ring->size_approx(), Ring::capacity());
}

TEST(SpscRing, DrainDeliversABatchInOrderAndRespectsTheLimit) {
  auto ring = std::make_unique<Ring>();
  for (std::uint64_t i = 0; i < 40; ++i) ASSERT_TRUE(ring->try_push(make_record(i)));
  std::vector<std::uint64_t> seen;
  EXPECT_EQ(ring->drain([&](const Record& r) { seen.push_back(r.serial); }, 25), 25u);
  EXPECT_EQ(ring->drain([&](const Record& r) { seen.push_back(r.serial); }), 15u);
  EXPECT_EQ(ring->drain([&](const Record& r) { seen.push_back(r.serial); }), 0u);
  ASSERT_EQ(seen.size(), 40u);
  for (std::uint64_t i = 0; i < 40; ++i) EXPECT_EQ(seen[i], i);
}

TEST(SpscRing, WrapsAroundManyTimes) {
  auto ring = std::make_unique<SpscRing<std::uint32_t, 4>>();
  std::uint32_t next_out = 0;
  for (std::uint32_t i = 0; i < 1000; ++i) {
    ASSERT_TRUE(ring->try_push(i));
    if (i % 3 == 2) {  // keep the ring partly filled while the indices wrap
      std::uint32_t out = 0;
      while (ring->try_pop(out)) EXPECT_EQ(out, next_out++);
    }
  }
}

// The producer retries while full (as a test only would): nothing is lost or reordered.
TEST(SpscRing, TwoThreadsLoseNothingWhenTheProducerWaitsForRoom) {
  constexpr std::uint64_t kItems = 500'000;
  auto ring = std::make_unique<Ring>();
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems; ++i) {
      while (!ring->try_push(make_record(i))) std::this_thread::yield();
    }
  });
  std::uint64_t expected = 0;
  std::uint64_t wrong = 0;
  while (expected < kItems) {
    const std::size_t got = ring->drain([&](const Record& r) {
      if (r.serial != expected || !is_complete(r)) ++wrong;
      ++expected;
    });
    if (got == 0) std::this_thread::yield();
  }
  producer.join();
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(expected, kItems);
}

// The producer never waits (as the RT thread): what is not dropped arrives complete and in order,
// and received + dropped accounts for every push.
TEST(SpscRing, TwoThreadsAccountForEveryItemWhenTheProducerDrops) {
  constexpr std::uint64_t kItems = 500'000;
  auto ring = std::make_unique<Ring>();
  std::uint64_t drops = 0;  // the producer's; read after join()
  std::atomic<bool> done{false};
  std::thread producer([&] {
    for (std::uint64_t i = 0; i < kItems; ++i) {
      if (!ring->try_push(make_record(i))) ++drops;
    }
    done.store(true, std::memory_order_release);
  });
  std::uint64_t received = 0;
  std::uint64_t wrong = 0;
  std::uint64_t last_serial = 0;
  bool first = true;
  auto consume = [&](const Record& r) {
    if (!is_complete(r) || (!first && r.serial <= last_serial)) ++wrong;
    first = false;
    last_serial = r.serial;
    ++received;
  };
  while (!done.load(std::memory_order_acquire)) ring->drain(consume);
  producer.join();
  ring->drain(consume);
  EXPECT_EQ(wrong, 0u);
  EXPECT_EQ(received + drops, kItems);
}

}  // namespace
}  // namespace jointd::rt
