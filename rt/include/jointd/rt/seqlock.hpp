// Seqlock over a small trivially copyable value: one writer that never waits, any number of
// readers that retry while a write is in progress. The payload lives in relaxed atomic words, so
// there is no data race (the rigtorp-style seqlock that memcpys a plain payload has one); the
// fences follow Boehm, "Can seqlocks get along with programming language memory models?" (2012).
//
// Use it where the real-time thread is the writer (acknowledgements, status snapshots) and the
// readers are not real time: a reader may spin for the duration of one write. For the opposite
// direction, where the real-time thread reads, use TripleBuffer, whose reader never retries.
#pragma once

#include <jointd/rt/cache_line.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <cstring>
#include <type_traits>

namespace jointd::rt {

template <class T>
requires std::is_trivially_copyable_v<T> && std::is_default_constructible_v<T>
class Seqlock {
 public:
  Seqlock() noexcept : Seqlock(T{}) {}
  explicit Seqlock(const T& initial) noexcept { store_words(initial); }

  // [RT] Writer side; one writer thread.
  void store(const T& value) noexcept {
    const std::uint64_t sequence = sequence_.load(std::memory_order_relaxed);
    sequence_.store(sequence + 1, std::memory_order_relaxed);
    std::atomic_thread_fence(std::memory_order_release);
    store_words(value);
    sequence_.store(sequence + 2, std::memory_order_release);
  }

  // Reader side, any thread; retries while a store is in progress.
  T load() const noexcept {
    Words words;
    for (;;) {
      const std::uint64_t before = sequence_.load(std::memory_order_acquire);
      if ((before & 1) != 0) continue;
      for (std::size_t i = 0; i < kWordCount; ++i) {
        words[i] = words_[i].load(std::memory_order_relaxed);
      }
      std::atomic_thread_fence(std::memory_order_acquire);
      if (sequence_.load(std::memory_order_relaxed) == before) break;
    }
    T value;
    // void*: T may have default member initialisers; being trivially copyable is what counts.
    std::memcpy(static_cast<void*>(&value), words.data(), sizeof(T));
    return value;
  }

 private:
  static constexpr std::size_t kWordCount = (sizeof(T) + 7) / 8;
  using Words = std::array<std::uint64_t, kWordCount>;

  void store_words(const T& value) noexcept {
    Words words{};
    std::memcpy(words.data(), &value, sizeof(T));
    for (std::size_t i = 0; i < kWordCount; ++i) {
      words_[i].store(words[i], std::memory_order_relaxed);
    }
  }

  alignas(kCacheLineSize) std::atomic<std::uint64_t> sequence_{0};
  std::array<std::atomic<std::uint64_t>, kWordCount> words_{};
};

}  // namespace jointd::rt
