#include "motion.hpp"

#include <gsl/gsl_errno.h>
#include <gsl/gsl_spline.h>
#include <boost/math/interpolators/cardinal_trigonometric.hpp>

#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <stdexcept>

namespace jointd::motion {

namespace {
constexpr double kTwoPi = 2 * std::numbers::pi;

void require_sizes(std::size_t a, std::size_t b, const char* what) {
  if (a != b) throw std::invalid_argument(std::string(what) + ": one value per joint is needed");
}
}  // namespace

// Built once off the RT path (the trigonometric coefficients by FFTW, the spline's by GSL);
// evaluating either is a loop over them, or a search and a cubic, without allocating.
struct JointPath::Interpolant {
  struct SplineFree {
    void operator()(gsl_spline* spline) const noexcept { gsl_spline_free(spline); }
  };
  std::optional<boost::math::interpolators::cardinal_trigonometric<std::vector<double>>>
      trigonometric;
  // Over [first, first + 1]: the keyframes' phases, then the first's again a cycle later.
  std::unique_ptr<gsl_spline, SplineFree> spline;
  double first = 0;

  // The spline's abscissa of `phase`, inside its domain whatever the phase (GSL's out-of-domain
  // error would call its handler, which aborts): a phase before the first keyframe is the end of
  // the cycle before.
  double abscissa(double phase) const noexcept {
    const double x = phase < first ? phase + 1 : phase;
    return x > first + 1 ? first + 1 : (x >= first ? x : first);  // NaN: the first keyframe
  }
};

JointPath::JointPath(double held) : held_(held) {}

JointPath::JointPath(const std::vector<double>& keyframes) {
  if (keyframes.empty()) throw std::invalid_argument("a joint path needs a keyframe");
  // Phases 0, 1/N, ...: a period of exactly 1 for every N.
  const double step = 1.0 / static_cast<double>(keyframes.size());
  auto interpolant = std::make_unique<Interpolant>();
  interpolant->trigonometric.emplace(keyframes, 0.0, step);
  interpolant_ = std::move(interpolant);
}

JointPath::JointPath(const std::vector<double>& phases, const std::vector<double>& keyframes) {
  if (phases.size() != keyframes.size() || phases.size() < 2) {
    throw std::invalid_argument("a spline path needs two keyframes or more, each with its phase");
  }
  for (std::size_t k = 0; k < phases.size(); ++k) {
    if (!(phases[k] >= 0 && phases[k] < 1) || (k > 0 && !(phases[k] > phases[k - 1]))) {
      throw std::invalid_argument("a spline path's phases increase in [0, 1)");
    }
  }
  // GSL's periodic spline wants the period closed: the first keyframe again, a cycle on.
  std::vector<double> x(phases), y(keyframes);
  x.push_back(phases.front() + 1);
  y.push_back(keyframes.front());
  auto interpolant = std::make_unique<Interpolant>();
  interpolant->first = phases.front();
  interpolant->spline.reset(gsl_spline_alloc(gsl_interp_cspline_periodic, x.size()));
  if (!interpolant->spline ||
      gsl_spline_init(interpolant->spline.get(), x.data(), y.data(), x.size()) != GSL_SUCCESS) {
    throw std::invalid_argument("GSL could not build the periodic spline");
  }
  interpolant_ = std::move(interpolant);
}

JointPath::~JointPath() = default;
JointPath::JointPath(JointPath&&) noexcept = default;
JointPath& JointPath::operator=(JointPath&&) noexcept = default;

// GSL's evaluations with no accelerator: a binary search of the keyframes, nothing allocated.
double JointPath::position(double phase) const noexcept {
  if (!interpolant_) return held_;
  if (interpolant_->trigonometric) return (*interpolant_->trigonometric)(phase);
  return gsl_spline_eval(interpolant_->spline.get(), interpolant_->abscissa(phase), nullptr);
}

double JointPath::rate(double phase) const noexcept {
  if (!interpolant_) return 0.0;
  if (interpolant_->trigonometric) return interpolant_->trigonometric->prime(phase);
  return gsl_spline_eval_deriv(interpolant_->spline.get(), interpolant_->abscissa(phase), nullptr);
}

double JointPath::curvature(double phase) const noexcept {
  if (!interpolant_) return 0.0;
  if (interpolant_->trigonometric) return interpolant_->trigonometric->double_prime(phase);
  return gsl_spline_eval_deriv2(interpolant_->spline.get(), interpolant_->abscissa(phase), nullptr);
}

CyclicMotion::CyclicMotion(std::size_t joints, double period_s)
    : joints_(joints), period_(period_s) {
  if (!(period_s > 0)) throw std::invalid_argument("a motion's period must be positive");
}

std::vector<double> CyclicMotion::rest_posture() const {
  std::vector<double> position(joints_), velocity(joints_);
  if (lead_in_s() > 0) {
    sample_lead_in(0.0, position, velocity);
  } else {
    sample(0.0, position, velocity);
  }
  return position;
}

KeyframedMotion::KeyframedMotion(std::vector<JointPath> paths, double period_s)
    : CyclicMotion(paths.size(), period_s), paths_(std::move(paths)) {}

void KeyframedMotion::sample(double phase, std::span<double> position,
                             std::span<double> velocity) const noexcept {
  for (std::size_t j = 0; j < joints_; ++j) {
    position[j] = paths_[j].position(phase);
    velocity[j] = paths_[j].rate(phase) / period_;
  }
}

void KeyframedMotion::sample_acceleration(double phase,
                                          std::span<double> acceleration) const noexcept {
  for (std::size_t j = 0; j < joints_; ++j) {
    acceleration[j] = paths_[j].curvature(phase) / (period_ * period_);
  }
}

RaisedCosineMotion::RaisedCosineMotion(std::vector<double> rest, std::vector<double> amplitude,
                                       double period_s)
    : CyclicMotion(rest.size(), period_s),
      rest_(std::move(rest)),
      amplitude_(std::move(amplitude)) {
  require_sizes(rest_.size(), amplitude_.size(), "raised cosine amplitude");
}

// The crouch's expressions at d4639dd, operation for operation: a refactor must not move a bit.
void RaisedCosineMotion::sample(double phase, std::span<double> position,
                                std::span<double> velocity) const noexcept {
  const double shape = 0.5 * (1 - std::cos(kTwoPi * phase));
  const double shape_rate = 0.5 * kTwoPi * std::sin(kTwoPi * phase) / period_;
  for (std::size_t j = 0; j < joints_; ++j) {
    position[j] = rest_[j] + amplitude_[j] * shape;
    velocity[j] = amplitude_[j] * shape_rate;
  }
}

void RaisedCosineMotion::sample_acceleration(double phase,
                                             std::span<double> acceleration) const noexcept {
  const double shape_curvature = 0.5 * kTwoPi * kTwoPi * std::cos(kTwoPi * phase);
  for (std::size_t j = 0; j < joints_; ++j) {
    acceleration[j] = amplitude_[j] * shape_curvature / (period_ * period_);
  }
}

TwoHarmonicsMotion::TwoHarmonicsMotion(std::vector<double> rest, std::vector<JointWave> waves,
                                       double period_s)
    : CyclicMotion(rest.size(), period_s), rest_(std::move(rest)), waves_(std::move(waves)) {
  require_sizes(rest_.size(), waves_.size(), "two harmonics waves");
}

// The gait's expressions at d4639dd, operation for operation: a refactor must not move a bit.
void TwoHarmonicsMotion::sample(double phase, std::span<double> position,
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

void TwoHarmonicsMotion::sample_acceleration(double phase,
                                             std::span<double> acceleration) const noexcept {
  const double omega = kTwoPi / period_;
  for (std::size_t j = 0; j < joints_; ++j) {
    const JointWave& w = waves_[j];
    const double angle = kTwoPi * (phase + w.shift);
    acceleration[j] =
        -omega * omega * (w.first * std::sin(angle) + 4 * w.second * std::sin(2 * angle));
  }
}

namespace {
std::vector<std::unique_ptr<CyclicMotion>> one(std::unique_ptr<CyclicMotion> motion) {
  std::vector<std::unique_ptr<CyclicMotion>> motions;
  motions.push_back(std::move(motion));
  return motions;
}
}  // namespace

Trajectory::Trajectory(std::vector<std::unique_ptr<CyclicMotion>> motions,
                       std::vector<std::string> names, std::size_t current, double settle_s)
    : motions_(std::move(motions)),
      names_(std::move(names)),
      default_(current),
      current_(current),
      settle_s_(settle_s) {
  if (current_ >= motions_.size()) throw std::invalid_argument("no such motion");
  require_sizes(names_.size(), motions_.size(), "motion names");
  const std::size_t joints = motions_[current_]->joints();
  for (const auto& m : motions_) {
    require_sizes(m->joints(), joints, "library motion");
    rest_.push_back(m->rest_posture());
  }
  start_ = rest_[current_];
  from_position_.resize(joints);
  from_velocity_.resize(joints);
  from_acceleration_.resize(joints);
  to_velocity_.resize(joints);
  to_acceleration_.resize(joints);
  scratch_.resize(joints);
}

Trajectory::Trajectory(std::unique_ptr<CyclicMotion> motion, double settle_s)
    : Trajectory(one(std::move(motion)), {"motion"}, 0, settle_s) {}

void Trajectory::set_start_posture(std::span<const double> measured) {
  require_sizes(measured.size(), start_.size(), "start posture");
  restart_from(measured);
}

void Trajectory::blend_into(std::size_t motion) noexcept {
  motions_[current_]->sample(0.0, from_position_, from_velocity_);
  motions_[current_]->sample_acceleration(0.0, from_acceleration_);
  aim_at(motion);
}

void Trajectory::blend_from(std::span<const double> posture, std::size_t motion) noexcept {
  std::copy(posture.begin(), posture.end(), from_position_.begin());
  std::fill(from_velocity_.begin(), from_velocity_.end(), 0.0);
  std::fill(from_acceleration_.begin(), from_acceleration_.end(), 0.0);
  aim_at(motion);
}

void Trajectory::aim_at(std::size_t motion) noexcept {
  current_ = motion;
  if (motions_[current_]->lead_in_s() > 0) {  // into its lead-in's first posture, still
    std::fill(to_velocity_.begin(), to_velocity_.end(), 0.0);
    std::fill(to_acceleration_.begin(), to_acceleration_.end(), 0.0);
  } else {
    motions_[current_]->sample(0.0, scratch_, to_velocity_);
    motions_[current_]->sample_acceleration(0.0, to_acceleration_);
  }
  switching_ = true;
}

// Quintic Hermite over the blend: position, velocity and acceleration of both ends.
void Trajectory::sample_blend(double time, Setpoints& out) const noexcept {
  const double d = settle_s_;
  const double u = std::clamp(time / d, 0.0, 1.0);
  const double u2 = u * u, u3 = u2 * u, u4 = u3 * u, u5 = u4 * u;
  const double h0 = 1 - 10 * u3 + 15 * u4 - 6 * u5, dh0 = -30 * u2 + 60 * u3 - 30 * u4;
  const double h1 = u - 6 * u3 + 8 * u4 - 3 * u5, dh1 = 1 - 18 * u2 + 32 * u3 - 15 * u4;
  const double h2 = 0.5 * (u2 - 3 * u3 + 3 * u4 - u5);
  const double dh2 = 0.5 * (2 * u - 9 * u2 + 12 * u3 - 5 * u4);
  const double h3 = 0.5 * (u3 - 2 * u4 + u5), dh3 = 0.5 * (3 * u2 - 8 * u3 + 5 * u4);
  const double h4 = -4 * u3 + 7 * u4 - 3 * u5, dh4 = -12 * u2 + 28 * u3 - 15 * u4;
  const double h5 = 1 - h0, dh5 = -dh0;
  const std::vector<double>& to = rest_[current_];
  for (std::size_t j = 0; j < to.size(); ++j) {
    const double p0 = from_position_[j], v0 = from_velocity_[j] * d;
    const double a0 = from_acceleration_[j] * d * d;
    const double v1 = to_velocity_[j] * d, a1 = to_acceleration_[j] * d * d;
    out.position[j] = p0 * h0 + v0 * h1 + a0 * h2 + a1 * h3 + v1 * h4 + to[j] * h5;
    out.velocity[j] = (p0 * dh0 + v0 * dh1 + a0 * dh2 + a1 * dh3 + v1 * dh4 + to[j] * dh5) / d;
  }
}

void Trajectory::sample(double time, Setpoints& out) const noexcept {
  out.lead_in = -1;
  out.lead_out = -1;
  if (time < settle_s_) {
    out.phase = 0;
    out.cycle = 0;
    out.cyclic = false;
    if (switching_) {
      sample_blend(time, out);
      return;
    }
    // Quintic blend 10u^3 - 15u^4 + 6u^5: zero velocity and acceleration at both ends.
    const double u = std::clamp(time / settle_s_, 0.0, 1.0);
    const double blend = u * u * u * (10 + u * (-15 + 6 * u));
    const double blend_rate = 30 * u * u * (1 - u) * (1 - u) / settle_s_;
    const std::vector<double>& rest = rest_[current_];
    for (std::size_t j = 0; j < rest.size(); ++j) {
      out.position[j] = start_[j] + (rest[j] - start_[j]) * blend;
      out.velocity[j] = (rest[j] - start_[j]) * blend_rate;
    }
    return;
  }
  const CyclicMotion& motion = *motions_[current_];
  const double lead_in = motion.lead_in_s();
  if (time - settle_s_ < lead_in) {
    out.phase = 0;
    out.cycle = 0;
    out.cyclic = false;
    out.lead_in = time - settle_s_;
    motion.sample_lead_in(out.lead_in, out.position, out.velocity);
    return;
  }
  const double cycles = (time - settle_s_ - lead_in) / motion.period();
  out.cycle = static_cast<std::uint64_t>(cycles);
  out.phase = cycles - std::floor(cycles);
  out.cyclic = true;
  motion.sample(out.phase, out.position, out.velocity);
}

}  // namespace jointd::motion
