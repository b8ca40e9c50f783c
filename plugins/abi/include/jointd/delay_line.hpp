// The activity queues of the phase-indexed learners (FAM, ILC): a fixed-capacity delay line that
// aligns a value with one measured `delay` ticks later. Header-only, allocation-free, [RT].
#pragma once

#include <array>
#include <cstddef>

namespace jointd::plugin {

// A fixed-capacity delay line: push one value per tick, read the one pushed `delay` ticks ago.
template <class T, std::size_t Capacity>
class DelayLine {
 public:
  static constexpr std::size_t kCapacity = Capacity;

  void push(const T& value) noexcept {
    head_ = (head_ + 1) % Capacity;
    items_[head_] = value;
    if (filled_ < Capacity) ++filled_;
  }
  // The value pushed `delay` pushes ago (0 = the newest); false until that much history exists.
  bool delayed(std::size_t delay, T& out) const noexcept {
    if (delay >= filled_) return false;
    out = items_[(head_ + Capacity - delay) % Capacity];
    return true;
  }
  void clear() noexcept { filled_ = 0; }

 private:
  std::array<T, Capacity> items_{};
  std::size_t head_ = 0;
  std::size_t filled_ = 0;
};

inline constexpr std::size_t kMaxDelayTicks = 63;

}  // namespace jointd::plugin
