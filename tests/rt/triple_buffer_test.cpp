#include <jointd/controller_abi.h>
#include <jointd/rt/triple_buffer.hpp>

#include <gtest/gtest.h>

#include <array>
#include <cstdint>
#include <thread>

namespace jointd::rt {
namespace {

// A controller's runtime parameters, as the daemon hands them to the RT thread.
struct Params {
  std::uint64_t serial = 0;
  std::array<double, JOINTD_MAX_PARAMS> values{};
};

Params make_params(std::uint64_t serial) {
  Params p{serial, {}};
  for (std::size_t i = 0; i < p.values.size(); ++i) {
    p.values[i] = static_cast<double>(serial) * 1000.0 + static_cast<double>(i);
  }
  return p;
}

bool is_complete(const Params& p) {
  for (std::size_t i = 0; i < p.values.size(); ++i) {
    if (p.values[i] != static_cast<double>(p.serial) * 1000.0 + static_cast<double>(i))
      return false;
  }
  return true;
}

TEST(TripleBuffer, StartsWithTheInitialValueAtGenerationZero) {
  TripleBuffer<Params> buffer(make_params(7));
  EXPECT_FALSE(buffer.fetch());
  EXPECT_EQ(buffer.current().serial, 7u);
  EXPECT_EQ(buffer.current_generation(), 0u);
  EXPECT_EQ(buffer.published_generation(), 0u);
  EXPECT_EQ(buffer.acknowledged().generation, 0u);
}

TEST(TripleBuffer, ReaderGetsThePublishedValueOnce) {
  TripleBuffer<Params> buffer(make_params(0));
  EXPECT_EQ(buffer.publish(make_params(1)), 1u);
  ASSERT_TRUE(buffer.fetch());
  EXPECT_EQ(buffer.current().serial, 1u);
  EXPECT_TRUE(is_complete(buffer.current()));
  EXPECT_EQ(buffer.current_generation(), 1u);
  EXPECT_FALSE(buffer.fetch());
  EXPECT_EQ(buffer.current().serial, 1u);
}

TEST(TripleBuffer, LastWriteWinsBetweenFetches) {
  TripleBuffer<Params> buffer(make_params(0));
  for (std::uint64_t serial = 1; serial <= 5; ++serial) buffer.publish(make_params(serial));
  ASSERT_TRUE(buffer.fetch());
  EXPECT_EQ(buffer.current().serial, 5u);
  EXPECT_EQ(buffer.current_generation(), 5u);
  EXPECT_FALSE(buffer.fetch());
}

TEST(TripleBuffer, WriterLearnsTheTickAtWhichAGenerationWasApplied) {
  TripleBuffer<Params> buffer(make_params(0));
  const std::uint64_t first = buffer.publish(make_params(1));
  ASSERT_TRUE(buffer.fetch());
  buffer.acknowledge(100);
  EXPECT_EQ(buffer.acknowledged().generation, first);
  EXPECT_EQ(buffer.acknowledged().tick, 100u);

  const std::uint64_t second = buffer.publish(make_params(2));
  EXPECT_EQ(buffer.acknowledged().generation, first) << "not applied until the reader fetches";
  ASSERT_TRUE(buffer.fetch());
  buffer.acknowledge(101);
  EXPECT_EQ(buffer.acknowledged().generation, second);
  EXPECT_EQ(buffer.acknowledged().tick, 101u);
}

// A non-RT writer publishing as fast as it can, an RT-like reader fetching as fast as it can:
// every value the reader sees is one the writer wrote whole, and generations only grow.
TEST(TripleBuffer, TwoThreadsSeeOnlyCompleteValuesInOrder) {
  constexpr std::uint64_t kValues = 200'000;
  TripleBuffer<Params> buffer(make_params(0));

  std::uint64_t generation_mismatches = 0;  // the writer's; read after join()
  std::thread writer([&] {
    for (std::uint64_t serial = 1; serial <= kValues; ++serial) {
      if (buffer.publish(make_params(serial)) != serial) ++generation_mismatches;
    }
  });

  std::uint64_t fetched = 0;
  std::uint64_t torn = 0;
  std::uint64_t out_of_order = 0;
  std::uint64_t last_generation = 0;
  std::uint64_t tick = 0;
  while (buffer.current_generation() < kValues) {
    ++tick;
    if (!buffer.fetch()) continue;
    ++fetched;
    const Params& p = buffer.current();
    if (!is_complete(p) || p.serial != buffer.current_generation()) ++torn;
    if (buffer.current_generation() <= last_generation) ++out_of_order;
    last_generation = buffer.current_generation();
    buffer.acknowledge(tick);
  }
  writer.join();

  EXPECT_EQ(generation_mismatches, 0u);
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_GT(fetched, 0u);
  EXPECT_EQ(buffer.current().serial, kValues);
  EXPECT_EQ(buffer.acknowledged().generation, kValues);
  EXPECT_EQ(buffer.acknowledged().tick, tick);
}

}  // namespace
}  // namespace jointd::rt
