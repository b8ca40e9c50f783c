#include "core/streamed_setpoints.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <utility>

namespace jointd::core {

namespace {
std::vector<double> limits_of(const StreamSettings& settings, std::size_t joints) {
  if (joints > kMaxJoints) throw std::invalid_argument("jointd supports at most 32 joints");
  if (settings.velocity_limits.empty()) {
    return std::vector<double>(joints, std::numeric_limits<double>::infinity());
  }
  if (settings.velocity_limits.size() != joints) {
    throw std::invalid_argument("a velocity limit per joint, or none");
  }
  return settings.velocity_limits;
}
}  // namespace

StreamedSetpoints::StreamedSetpoints(std::size_t joints, StreamSettings settings,
                                     double trajectory_period_s)
    : settings_(std::move(settings)),
      period_(trajectory_period_s),
      // The ticks a timeout spans, rounded up, so it is never shorter than declared.
      timeout_ticks_(static_cast<std::uint64_t>(std::ceil(settings_.timeout_s / period_ - 1e-9))),
      limits_(limits_of(settings_, joints)),
      position_(joints, 0.0),
      velocity_(joints, 0.0) {
  setpoints_.position = position_;
  setpoints_.velocity = velocity_;
}

std::uint64_t StreamedSetpoints::request(bool on) noexcept {
  ++next_request_;
  request_.store((next_request_ << 1) | (on ? 1u : 0u), std::memory_order_release);
  return next_request_;
}

StreamCounters StreamedSetpoints::counters() const noexcept {
  StreamCounters c;
  c.samples = samples_.load(std::memory_order_relaxed);
  c.holds = holds_.load(std::memory_order_relaxed);
  c.slew_limited = slew_limited_.load(std::memory_order_relaxed);
  return c;
}

void StreamedSetpoints::set_state(StreamState state, StreamEnd end, double time) noexcept {
  state_ = state;
  published_.state = state;
  published_.end = end;
  published_.since_s = time;
  status_.store(published_);
}

StreamedSetpoints::Change StreamedSetpoints::serve(bool armed, bool idle, bool motion_start,
                                                   double time) noexcept {
  const std::uint64_t word = request_.load(std::memory_order_acquire);
  const std::uint64_t number = word >> 1;
  if (number != published_.request) {
    published_.request = number;
    const bool on = (word & 1u) != 0;
    if (on && active()) {
      // A new session goes on from where the set-points are.
      published_.session = number;
      std::copy(position_.begin(), position_.end(), published_.entry.begin());
      status_.store(published_);
    } else if (on && (!armed || !idle)) {
      set_state(StreamState::kOff, armed ? StreamEnd::kMotionBusy : StreamEnd::kDrives, time);
    } else if (on) {
      published_.session = number;
      return Change::kEnter;
    } else if (active()) {
      set_state(StreamState::kOff, StreamEnd::kStopped, time);
      return Change::kLeft;
    } else {
      status_.store(published_);  // nothing to stop; served
    }
  }
  if (active() && (!armed || motion_start)) {
    set_state(StreamState::kOff, armed ? StreamEnd::kMotionStarted : StreamEnd::kDrives, time);
    return Change::kLeft;
  }
  return Change::kNone;
}

void StreamedSetpoints::enter(std::span<const double> posture, double time) noexcept {
  std::copy(posture.begin(), posture.end(), position_.begin());
  std::fill(velocity_.begin(), velocity_.end(), 0.0);
  std::copy(posture.begin(), posture.end(), published_.entry.begin());
  quiet_ticks_ = 0;
  set_state(StreamState::kStreaming, StreamEnd::kNone, time);
}

const motion::Setpoints& StreamedSetpoints::advance(double time) noexcept {
  if (frames_.fetch() && frames_.current().session == published_.session) {
    const StreamFrame& frame = frames_.current();
    for (std::size_t j = 0; j < position_.size(); ++j) {
      if ((frame.named & (std::uint32_t{1} << j)) == 0) continue;
      const double largest = limits_[j] * period_;
      const double step = frame.position[j] - position_[j];
      if (std::abs(step) > largest * (1 + 1e-9))
        slew_limited_.fetch_add(1, std::memory_order_relaxed);
      position_[j] += std::clamp(step, -largest, largest);
      velocity_[j] = frame.velocity[j];
    }
    quiet_ticks_ = 0;
    samples_.fetch_add(1, std::memory_order_relaxed);
    if (state_ == StreamState::kHolding) set_state(StreamState::kStreaming, StreamEnd::kNone, time);
  } else if (++quiet_ticks_ > timeout_ticks_ && state_ == StreamState::kStreaming) {
    // Where the last sample put it, still: no step in position.
    std::fill(velocity_.begin(), velocity_.end(), 0.0);
    holds_.fetch_add(1, std::memory_order_relaxed);
    set_state(StreamState::kHolding, StreamEnd::kNone, time);
  }
  return setpoints_;
}

}  // namespace jointd::core
