#include <jointd/rt/mailbox.hpp>

#include <gtest/gtest.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <functional>
#include <optional>
#include <thread>

namespace jointd::rt {
namespace {

TEST(Mailbox, OneRequestAtATimeFromPostToCollect) {
  Mailbox mailbox;
  std::array<std::byte, 16> buffer{};
  EXPECT_EQ(mailbox.pending(), nullptr);

  const auto ticket = mailbox.try_post(Request{3, 7, buffer});
  ASSERT_TRUE(ticket.has_value());
  EXPECT_FALSE(mailbox.try_post(Request{4, 0, {}}).has_value()) << "busy until collected";

  const Request* request = mailbox.pending();
  ASSERT_NE(request, nullptr);
  EXPECT_EQ(request->kind, 3u);
  EXPECT_EQ(request->target, 7u);
  EXPECT_EQ(request->payload.data(), buffer.data());
  EXPECT_EQ(request->payload.size(), buffer.size());
  EXPECT_FALSE(mailbox.try_collect(*ticket).has_value()) << "not done yet";

  mailbox.complete(-2, 42);
  EXPECT_EQ(mailbox.pending(), nullptr);
  EXPECT_FALSE(mailbox.try_collect(*ticket + 1).has_value()) << "someone else's ticket";
  const auto completion = mailbox.try_collect(*ticket);
  ASSERT_TRUE(completion.has_value());
  EXPECT_EQ(completion->status, -2);
  EXPECT_EQ(completion->tick, 42u);
  EXPECT_FALSE(mailbox.try_collect(*ticket).has_value()) << "collected once";

  const auto next = mailbox.try_post(Request{5, 0, {}});
  ASSERT_TRUE(next.has_value());
  EXPECT_GT(*next, *ticket);
}

// An RT-like thread serves one request per tick; two requester threads post, wait and collect.
// Every requester gets its own answer, with the payload the RT side wrote, at growing ticks.
TEST(Mailbox, ServesSeveralRequesterThreadsWithoutMixingAnswers) {
  constexpr std::uint32_t kRequestsPerThread = 2000;
  Mailbox mailbox;
  std::atomic<bool> stop{false};

  std::thread rt([&] {
    std::uint64_t tick = 0;
    while (!stop.load(std::memory_order_relaxed)) {
      ++tick;
      const Request* request = mailbox.pending();
      if (request == nullptr) {
        std::this_thread::yield();
        continue;
      }
      const std::uint64_t answer = std::uint64_t{request->kind} * 1'000'000 + request->target;
      std::memcpy(request->payload.data(), &answer, sizeof(answer));
      mailbox.complete(static_cast<std::int32_t>(request->target), tick);
    }
  });

  auto requester = [&](std::uint32_t kind, std::uint32_t& wrong) {
    std::uint64_t last_tick = 0;
    for (std::uint32_t target = 0; target < kRequestsPerThread; ++target) {
      std::array<std::byte, sizeof(std::uint64_t)> payload{};
      std::optional<Mailbox::Ticket> ticket;
      while (!(ticket = mailbox.try_post(Request{kind, target, payload}))) {
        std::this_thread::yield();
      }
      std::optional<Completion> done;
      while (!(done = mailbox.try_collect(*ticket))) std::this_thread::yield();
      std::uint64_t answer = 0;
      std::memcpy(&answer, payload.data(), sizeof(answer));
      if (answer != std::uint64_t{kind} * 1'000'000 + target) ++wrong;
      if (done->status != static_cast<std::int32_t>(target) || done->tick <= last_tick) ++wrong;
      last_tick = done->tick;
    }
  };
  std::uint32_t wrong_a = 0;
  std::uint32_t wrong_b = 0;
  std::thread a(requester, 1u, std::ref(wrong_a));
  std::thread b(requester, 2u, std::ref(wrong_b));
  a.join();
  b.join();
  stop.store(true);
  rt.join();
  EXPECT_EQ(wrong_a, 0u);
  EXPECT_EQ(wrong_b, 0u);
}

}  // namespace
}  // namespace jointd::rt
