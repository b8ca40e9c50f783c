// Bounded single-producer single-consumer ring, lock-free and wait-free on both sides: the
// real-time thread pushes telemetry records, a normal-priority thread drains them. A full ring
// refuses the push (the producer counts the drop); nothing ever blocks.
//
// Indices run freely and are masked by N - 1 (N a power of two), so all N slots are usable. Each
// side keeps a cached copy of the other side's index and rereads the shared one only when the
// cache says full (producer) or empty (consumer), which keeps the cache lines from bouncing.
//
// Storage is inline (N * sizeof(T) bytes): create the ring with std::make_unique before the RT
// thread starts; value-initialisation touches every page, so the RT side takes no page faults.
#pragma once

#include <jointd/rt/cache_line.hpp>

#include <array>
#include <atomic>
#include <bit>
#include <cstddef>
#include <type_traits>

namespace jointd::rt {

template <class T, std::size_t N>
requires std::is_trivially_copyable_v<T> && std::is_default_constructible_v<T> &&
    (std::has_single_bit(N)) class SpscRing {
 public:
  static constexpr std::size_t capacity() noexcept { return N; }

  // [RT] Producer side. False when the ring is full; the item is not stored.
  bool try_push(const T& item) noexcept {
    const std::size_t tail = producer_.tail.load(std::memory_order_relaxed);
    if (tail - producer_.cached_head == N) {
      producer_.cached_head = consumer_.head.load(std::memory_order_acquire);
      if (tail - producer_.cached_head == N) return false;
    }
    slots_[tail & kMask] = item;
    producer_.tail.store(tail + 1, std::memory_order_release);
    return true;
  }

  // Consumer side. False when the ring is empty.
  bool try_pop(T& out) noexcept {
    const std::size_t head = consumer_.head.load(std::memory_order_relaxed);
    if (head == consumer_.cached_tail) {
      consumer_.cached_tail = producer_.tail.load(std::memory_order_acquire);
      if (head == consumer_.cached_tail) return false;
    }
    out = slots_[head & kMask];
    consumer_.head.store(head + 1, std::memory_order_release);
    return true;
  }

  // Consumer side: calls consume(const T&) for up to max_items queued items in order and frees
  // their slots in one step afterwards. Returns how many were consumed. Should consume throw,
  // nothing is freed and the whole batch is delivered again by the next drain.
  template <class Consume>
  std::size_t drain(Consume&& consume, std::size_t max_items = N) {
    const std::size_t head = consumer_.head.load(std::memory_order_relaxed);
    consumer_.cached_tail = producer_.tail.load(std::memory_order_acquire);
    const std::size_t available = consumer_.cached_tail - head;
    const std::size_t count = available < max_items ? available : max_items;
    for (std::size_t i = 0; i < count; ++i) consume(slots_[(head + i) & kMask]);
    consumer_.head.store(head + count, std::memory_order_release);
    return count;
  }

  // Any thread: a snapshot that may be stale by the time it is used.
  std::size_t size_approx() const noexcept {
    const std::size_t head = consumer_.head.load(std::memory_order_acquire);
    const std::size_t tail = producer_.tail.load(std::memory_order_acquire);
    return tail - head;
  }

 private:
  static constexpr std::size_t kMask = N - 1;

  struct alignas(kCacheLineSize) ProducerState {
    std::atomic<std::size_t> tail{0};  // next slot to fill
    std::size_t cached_head = 0;
  };
  struct alignas(kCacheLineSize) ConsumerState {
    std::atomic<std::size_t> head{0};  // next slot to read
    std::size_t cached_tail = 0;
  };

  ProducerState producer_;
  ConsumerState consumer_;
  alignas(kCacheLineSize) std::array<T, N> slots_{};
};

}  // namespace jointd::rt
