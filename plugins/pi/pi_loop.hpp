// The PI velocity loop of one joint: u = Kp·e + I, clamped to ±output_limit, with the integral I
// kept already multiplied by Ki (I += Ki·e·dt) so that a gain change leaves the output continuous.
// Pure arithmetic, no ABI types, so tests and benchmarks drive it directly.
#pragma once

#include <cstdint>

namespace jointd::pi {

// Order matches the choices of the `anti_windup` parameter.
enum class AntiWindup : int {
  kBackCalculation = 0,  // dI/dt = Ki·e + Kt·(u_sat − u) drains the integral while saturated
  kConditional = 1,      // stop integrating while saturated and the error pushes further out
  kNone = 2,             // plain integrator, winds up (kept for comparison and diagnosis)
};

struct PiSettings {
  double kp = 0.0;            // V/(rad/s)
  double ki = 0.0;            // V/rad
  double output_limit = 0.0;  // V, symmetric clamp
  AntiWindup anti_windup = AntiWindup::kBackCalculation;
  double tracking_gain = 0.0;  // 1/s, back-calculation only
};

class PiLoop {
 public:
  // period_s > 0; settings within the declared ranges (checked by the plugin adapter).
  PiLoop(double period_s, const PiSettings& settings) noexcept;

  // [RT] New gains take effect on the next update without a jump in the output: Ki lives inside
  // the integral already, and a Kp change is absorbed into the integral at the last error.
  void set_settings(const PiSettings& settings) noexcept;

  // [RT] Clears the integral and the held output (on activate).
  void reset() noexcept;

  // [RT] One tick: returns the clamped motor command in V. A non-finite setpoint or measurement
  // gives 0 V for the tick (never a held voltage: that drives a motor blind), leaves the integral
  // alone and is counted; the next finite one carries on.
  double update(double setpoint, double measured) noexcept;

  double period_s() const noexcept { return period_s_; }
  const PiSettings& settings() const noexcept { return settings_; }
  double integral() const noexcept { return integral_; }
  double output() const noexcept { return output_; }
  bool saturated() const noexcept { return saturated_; }
  std::uint64_t non_finite_inputs() const noexcept { return non_finite_inputs_; }

 private:
  double period_s_;
  PiSettings settings_;
  double tracking_step_;     // share of the clamped excess drained per tick, from Kt and dt
  double integral_ = 0.0;    // V, already multiplied by Ki
  double last_error_ = 0.0;  // rad/s, for bumpless Kp changes
  double output_ = 0.0;      // V, after the clamp
  bool saturated_ = false;
  std::uint64_t non_finite_inputs_ = 0;
};

}  // namespace jointd::pi
