#include "load_cells.hpp"

#include <algorithm>
#include <span>

namespace jointd::sim {

namespace {

// The load cells draw from a stream of their own, so switching their noise on leaves the boards'
// frame losses and encoder noise (seeded by the same hal.sim.seed) exactly as they were.
constexpr std::uint64_t kLoadCellStream = 0x10adce11f007ULL;

}  // namespace

LoadCells::LoadCells(std::span<const hal::FootInfo> feet, const FootSensorSettings& settings,
                     std::uint64_t seed)
    : settings_(settings),
      random_(seed ^ kLoadCellStream),
      slots_(settings.delay_ticks + 1u),
      samples_(slots_ * feet.size()) {
  for (const hal::FootInfo& foot : feet) cells_.push_back(foot.cells);
}

void LoadCells::measure(std::span<const hal::FootState> truth,
                        std::span<hal::FootState> into) noexcept {
  for (std::size_t f = 0; f < cells_.size(); ++f) {
    into[f].valid = true;
    for (std::size_t c = 0; c < cells_[f]; ++c) {
      double reading = truth[f].force[c] + settings_.offset_n;
      if (settings_.noise_n > 0) reading += settings_.noise_n * unit_normal_(random_);
      into[f].force[c] = std::clamp(reading, 0.0, settings_.saturation_n);
    }
  }
}

void LoadCells::start(std::span<const hal::FootState> truth) noexcept {
  const std::size_t feet = cells_.size();
  measure(truth, std::span(samples_).first(feet));
  for (std::size_t slot = 1; slot < slots_; ++slot) {
    std::copy_n(samples_.begin(), feet,
                samples_.begin() + static_cast<std::ptrdiff_t>(slot * feet));
  }
  next_ = 0;
}

void LoadCells::sample(std::span<const hal::FootState> truth) noexcept {
  const std::size_t feet = cells_.size();
  measure(truth, std::span(samples_).subspan(next_ * feet, feet));
  next_ = (next_ + 1) % slots_;
}

void LoadCells::read(std::span<hal::FootState> out) const noexcept {
  // next_ is the oldest slot, delay_ticks periods before the newest (the newest when undelayed).
  const std::size_t feet = cells_.size();
  std::copy_n(samples_.begin() + static_cast<std::ptrdiff_t>(next_ * feet),
              std::min(feet, out.size()), out.begin());
}

}  // namespace jointd::sim
