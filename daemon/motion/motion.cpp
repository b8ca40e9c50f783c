#include "motion.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace jointd::motion {

namespace {
constexpr double kTwoPi = 2 * std::numbers::pi;

void require_sizes(std::size_t a, std::size_t b, const char* what) {
  if (a != b) throw std::invalid_argument(std::string(what) + ": one value per joint is needed");
}
}  // namespace

std::vector<double> CyclicMotion::rest_posture() const {
  std::vector<double> position(joints_), velocity(joints_);
  sample(0.0, position, velocity);
  return position;
}

Crouch::Crouch(std::vector<double> rest, std::vector<double> amplitude, double period_s)
    : CyclicMotion(rest.size()),
      rest_(std::move(rest)),
      amplitude_(std::move(amplitude)),
      period_(period_s) {
  require_sizes(rest_.size(), amplitude_.size(), "crouch amplitude");
  if (!(period_s > 0)) throw std::invalid_argument("crouch period must be positive");
}

void Crouch::sample(double phase, std::span<double> position,
                    std::span<double> velocity) const noexcept {
  const double shape = 0.5 * (1 - std::cos(kTwoPi * phase));
  const double shape_rate = 0.5 * kTwoPi * std::sin(kTwoPi * phase) / period_;
  for (std::size_t j = 0; j < joints_; ++j) {
    position[j] = rest_[j] + amplitude_[j] * shape;
    velocity[j] = amplitude_[j] * shape_rate;
  }
}

Gait::Gait(std::vector<double> rest, std::vector<JointWave> waves, double period_s)
    : CyclicMotion(rest.size()),
      rest_(std::move(rest)),
      waves_(std::move(waves)),
      period_(period_s) {
  require_sizes(rest_.size(), waves_.size(), "gait waves");
  if (!(period_s > 0)) throw std::invalid_argument("gait period must be positive");
}

void Gait::sample(double phase, std::span<double> position,
                  std::span<double> velocity) const noexcept {
  const double omega = kTwoPi / period_;
  for (std::size_t j = 0; j < joints_; ++j) {
    const JointWave& w = waves_[j];
    const double angle = kTwoPi * (phase + w.shift);
    // Both harmonics are zero at phase 0 only after subtracting their value there.
    position[j] = rest_[j] + w.first * (std::sin(angle) - std::sin(kTwoPi * w.shift)) +
                  w.second * (std::sin(2 * angle) - std::sin(2 * kTwoPi * w.shift));
    velocity[j] = omega * (w.first * std::cos(angle) + 2 * w.second * std::cos(2 * angle));
  }
}

Trajectory::Trajectory(std::unique_ptr<CyclicMotion> motion, double settle_s)
    : motion_(std::move(motion)), settle_s_(settle_s), rest_(motion_->rest_posture()) {
  start_ = rest_;
}

void Trajectory::set_start_posture(std::span<const double> measured) {
  require_sizes(measured.size(), rest_.size(), "start posture");
  restart_from(measured);
}

void Trajectory::sample(double time, Setpoints& out) const noexcept {
  if (time < settle_s_) {
    // Quintic blend 10u^3 - 15u^4 + 6u^5: zero velocity and acceleration at both ends.
    const double u = std::clamp(time / settle_s_, 0.0, 1.0);
    const double blend = u * u * u * (10 + u * (-15 + 6 * u));
    const double blend_rate = 30 * u * u * (1 - u) * (1 - u) / settle_s_;
    for (std::size_t j = 0; j < rest_.size(); ++j) {
      out.position[j] = start_[j] + (rest_[j] - start_[j]) * blend;
      out.velocity[j] = (rest_[j] - start_[j]) * blend_rate;
    }
    out.phase = 0;
    out.cycle = 0;
    out.cyclic = false;
    return;
  }
  const double cycles = (time - settle_s_) / motion_->period();
  out.cycle = static_cast<std::uint64_t>(cycles);
  out.phase = cycles - std::floor(cycles);
  out.cyclic = true;
  motion_->sample(out.phase, out.position, out.velocity);
}

}  // namespace jointd::motion
