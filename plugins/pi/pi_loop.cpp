#include "pi_loop.hpp"

#include <algorithm>
#include <cmath>

namespace jointd::pi {
namespace {

// The tracking term alone moves the integral and the excess u − u_sat one for one, so the excess
// decays as exp(−Kt·t). Taking that exactly, instead of the Euler step Kt·dt, stays stable for any
// gain: at Kt·dt ≫ 1 it drains the whole excess in one tick and never overshoots.
double tracking_step(double tracking_gain, double period_s) noexcept {
  return -std::expm1(-tracking_gain * period_s);
}

}  // namespace

PiLoop::PiLoop(double period_s, const PiSettings& settings) noexcept
    : period_s_(period_s),
      settings_(settings),
      tracking_step_(tracking_step(settings.tracking_gain, period_s)) {}

void PiLoop::set_settings(const PiSettings& settings) noexcept {
  // Keeps u = Kp·e + I unchanged at the last error, so the new Kp starts where the old one ended.
  integral_ += (settings_.kp - settings.kp) * last_error_;
  settings_ = settings;
  tracking_step_ = tracking_step(settings.tracking_gain, period_s_);
}

void PiLoop::reset() noexcept {
  integral_ = 0.0;
  last_error_ = 0.0;
  output_ = 0.0;
  saturated_ = false;
}

double PiLoop::update(double setpoint, double measured) noexcept {
  if (!std::isfinite(setpoint) || !std::isfinite(measured)) {
    ++non_finite_inputs_;
    output_ = 0.0;
    saturated_ = false;
    return output_;
  }
  const double error = setpoint - measured;
  const double limit = settings_.output_limit;
  const double unclamped = settings_.kp * error + integral_;
  const double clamped = std::clamp(unclamped, -limit, limit);
  saturated_ = clamped != unclamped;

  double step = settings_.ki * error * period_s_;
  switch (settings_.anti_windup) {
    case AntiWindup::kBackCalculation:
      step += tracking_step_ * (clamped - unclamped);
      break;
    case AntiWindup::kConditional: {
      const bool pushes_further =
          (unclamped > limit && error > 0.0) || (unclamped < -limit && error < 0.0);
      if (pushes_further) step = 0.0;
      break;
    }
    case AntiWindup::kNone:
      break;
  }
  integral_ += step;
  last_error_ = error;
  output_ = clamped;
  return clamped;
}

}  // namespace jointd::pi
