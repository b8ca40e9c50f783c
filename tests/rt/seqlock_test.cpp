#include <jointd/rt/seqlock.hpp>

#include <gtest/gtest.h>

#include <atomic>
#include <cstdint>
#include <thread>

namespace jointd::rt {
namespace {

// Three fields tied to each other, so a torn read shows; 20 bytes, not a multiple of a word.
struct Status {
  std::uint64_t serial = 0;
  std::uint64_t twice = 0;
  std::uint32_t low_bits = 0;
};

Status make_status(std::uint64_t serial) {
  return Status{serial, serial * 2, static_cast<std::uint32_t>(serial)};
}

TEST(Seqlock, LoadReturnsTheInitialThenTheStoredValue) {
  Seqlock<Status> lock(make_status(3));
  EXPECT_EQ(lock.load().serial, 3u);
  lock.store(make_status(4));
  const Status s = lock.load();
  EXPECT_EQ(s.serial, 4u);
  EXPECT_EQ(s.twice, 8u);
  EXPECT_EQ(s.low_bits, 4u);
}

TEST(Seqlock, ReadersNeverSeeATornValue) {
  constexpr std::uint64_t kValues = 200'000;
  Seqlock<Status> lock;
  std::atomic<bool> done{false};
  std::thread writer([&] {
    for (std::uint64_t serial = 1; serial <= kValues; ++serial) lock.store(make_status(serial));
    done.store(true);
  });
  std::uint64_t torn = 0;
  std::uint64_t backwards = 0;
  std::uint64_t previous = 0;
  while (!done.load()) {
    const Status s = lock.load();
    if (s.twice != s.serial * 2 || s.low_bits != static_cast<std::uint32_t>(s.serial)) ++torn;
    if (s.serial < previous) ++backwards;
    previous = s.serial;
  }
  writer.join();
  EXPECT_EQ(torn, 0u);
  EXPECT_EQ(backwards, 0u);
  EXPECT_EQ(lock.load().serial, kValues);
}

}  // namespace
}  // namespace jointd::rt
