// Triple buffer: hands the newest complete value from one non-RT writer to one real-time reader.
// Both sides are wait-free: the writer copies into its private slot and swaps it into the middle;
// the reader, when the middle holds something newer, swaps it out. Neither side ever waits for or
// retries against the other, so the reader always holds a value the writer wrote whole, and
// intermediate values the reader did not pick up in time are skipped (last write wins).
//
// Every published value carries a generation (1, 2, ...; the initial value is generation 0). After
// the reader has applied a value it acknowledges it with its tick, and the writer side learns from
// acknowledged() which generation took effect at which tick — how a runtime parameter change is
// answered with "took effect at tick N".
//
// Threads: one writer thread at a time (serialise several writers off the RT path), one reader
// thread; acknowledged() may be called from any thread.
#pragma once

#include <jointd/rt/cache_line.hpp>
#include <jointd/rt/seqlock.hpp>

#include <array>
#include <atomic>
#include <cstdint>
#include <type_traits>

namespace jointd::rt {

struct Acknowledgement {
  std::uint64_t generation = 0;  // the newest generation the reader has applied
  std::uint64_t tick = 0;        // the reader's tick at which it did
};

template <class T>
requires std::is_trivially_copyable_v<T>
class TripleBuffer {
 public:
  explicit TripleBuffer(const T& initial) noexcept
      : slots_{Slot{initial, 0}, Slot{initial, 0}, Slot{initial, 0}} {}

  // Writer side. Returns the generation of the published value.
  std::uint64_t publish(const T& value) noexcept {
    Slot& slot = slots_[writer_.back];
    slot.value = value;
    slot.generation = ++writer_.generation;
    // Release: the slot's contents travel with the index. Acquire: the reader is done with the
    // slot it hands back before the writer overwrites it.
    const std::uint8_t previous =
        middle_.exchange(writer_.back | kFresh, std::memory_order_acq_rel);
    writer_.back = previous & kIndexMask;
    return writer_.generation;
  }

  // Writer side: the generation of the last publish() (0 before the first).
  std::uint64_t published_generation() const noexcept { return writer_.generation; }

  // Any thread: what the reader last acknowledged.
  Acknowledgement acknowledged() const noexcept { return acknowledgement_.load(); }

  // [RT] Reader side: take the newest published value if there is one. True when current()
  // changed. A plain load first, so the common case (nothing new) costs no read-modify-write.
  bool fetch() noexcept {
    if ((middle_.load(std::memory_order_relaxed) & kFresh) == 0) return false;
    const std::uint8_t previous = middle_.exchange(reader_.front, std::memory_order_acq_rel);
    reader_.front = previous & kIndexMask;
    return true;
  }

  // [RT] Reader side: the value taken by the last fetch() (the initial value before any).
  const T& current() const noexcept { return slots_[reader_.front].value; }
  std::uint64_t current_generation() const noexcept { return slots_[reader_.front].generation; }

  // [RT] Reader side: report that current() has been applied at `tick`.
  void acknowledge(std::uint64_t tick) noexcept {
    acknowledgement_.store(Acknowledgement{current_generation(), tick});
  }

 private:
  static constexpr std::uint8_t kIndexMask = 0x3;
  static constexpr std::uint8_t kFresh = 0x4;  // the middle slot holds a value not yet fetched

  struct alignas(kCacheLineSize) Slot {
    T value;
    std::uint64_t generation;
  };
  // Each side's private state on its own cache line, away from the other side's.
  struct alignas(kCacheLineSize) WriterState {
    std::uint8_t back = 1;
    std::uint64_t generation = 0;
  };
  struct alignas(kCacheLineSize) ReaderState {
    std::uint8_t front = 0;
  };

  std::array<Slot, 3> slots_;
  alignas(kCacheLineSize) std::atomic<std::uint8_t> middle_{2};
  WriterState writer_;
  ReaderState reader_;
  Seqlock<Acknowledgement> acknowledgement_;
};

}  // namespace jointd::rt
