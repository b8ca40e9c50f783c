#include "motion/gait_motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace jointd::motion {

namespace {

std::vector<JointPath> stride_paths(const std::vector<std::vector<double>>& tracks,
                                    std::size_t lead_in, std::size_t stride) {
  std::vector<JointPath> paths;
  for (const std::vector<double>& track : tracks) {
    if (track.size() != lead_in + stride + 1)
      throw std::invalid_argument("a gait's track needs the lead-in's and a stride's samples");
    const auto first = track.begin() + static_cast<std::ptrdiff_t>(lead_in);
    paths.emplace_back(std::vector<double>(first, first + static_cast<std::ptrdiff_t>(stride)));
  }
  return paths;
}

}  // namespace

GaitMotion::GaitMotion(const std::vector<std::vector<double>>& tracks,
                       std::vector<GaitPoint> points, std::vector<std::vector<double>> shift_x,
                       std::vector<std::vector<double>> shift_y, std::size_t lead_in,
                       std::size_t stride, double dt)
    : CyclicMotion(tracks.size(), static_cast<double>(stride) * dt),
      stride_(stride_paths(tracks, lead_in, stride), static_cast<double>(stride) * dt),
      points_(std::move(points)),
      shift_x_(std::move(shift_x)),
      shift_y_(std::move(shift_y)),
      lead_in_(lead_in),
      stride_samples_(stride),
      dt_(dt) {
  if (points_.size() != lead_in + stride + 1 || shift_x_.size() != tracks.size() ||
      shift_y_.size() != tracks.size())
    throw std::invalid_argument("a gait's plan needs the lead-in's and a stride's samples");
  for (std::size_t j = 0; j < tracks.size(); ++j) {
    if (shift_x_[j].size() != points_.size() || shift_y_[j].size() != points_.size())
      throw std::invalid_argument("a gait's Jacobian needs the plan's samples");
  }
  for (const std::vector<double>& track : tracks) {
    lead_in_tracks_.emplace_back(track.begin(),
                                 track.begin() + static_cast<std::ptrdiff_t>(lead_in + 2));
  }
}

void GaitMotion::sample(double phase, std::span<double> position,
                        std::span<double> velocity) const noexcept {
  stride_.sample(phase, position, velocity);
}

void GaitMotion::sample_acceleration(double phase, std::span<double> acceleration) const noexcept {
  stride_.sample_acceleration(phase, acceleration);
}

// Cubic Hermite through the samples, the slopes their central differences (the first still):
// continuous in position and velocity, into the stride's samples at its end.
void GaitMotion::sample_lead_in(double time, std::span<double> position,
                                std::span<double> velocity) const noexcept {
  const double at = std::clamp(time / dt_, 0.0, static_cast<double>(lead_in_));
  const auto i = std::min(static_cast<std::size_t>(at), lead_in_ - 1);
  const double u = at - static_cast<double>(i);
  const double u2 = u * u, u3 = u2 * u;
  const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = 1 - h00, h11 = u3 - u2;
  const double d00 = 6 * u2 - 6 * u, d10 = 3 * u2 - 4 * u + 1, d11 = 3 * u2 - 2 * u;
  for (std::size_t j = 0; j < lead_in_tracks_.size(); ++j) {
    const std::vector<double>& p = lead_in_tracks_[j];
    const double m0 = i == 0 ? 0.0 : 0.5 * (p[i + 1] - p[i - 1]);
    const double m1 = 0.5 * (p[i + 2] - p[i]);
    position[j] = h00 * p[i] + h10 * m0 + h01 * p[i + 1] + h11 * m1;
    velocity[j] = (d00 * (p[i] - p[i + 1]) + d10 * m0 + d11 * m1) / dt_;
  }
}

GaitPoint GaitMotion::point_at(double sample) const noexcept {
  const double last = static_cast<double>(points_.size() - 1);
  const double at = std::clamp(sample, 0.0, last);
  const auto i = std::min(static_cast<std::size_t>(at), points_.size() - 2);
  const double u = at - static_cast<double>(i);
  const GaitPoint& a = points_[i];
  const GaitPoint& b = points_[i + 1];
  GaitPoint out = u < 0.5 ? a : b;
  out.zmp_x = a.zmp_x + (b.zmp_x - a.zmp_x) * u;
  out.zmp_y = a.zmp_y + (b.zmp_y - a.zmp_y) * u;
  out.step = a.step + (b.step - a.step) * u;
  return out;
}

void GaitMotion::shift(double phase, double lead_in, double dx, double dy,
                       std::span<double> change) const noexcept {
  const double at = lead_in >= 0
                        ? std::min(lead_in / dt_, static_cast<double>(lead_in_))
                        : static_cast<double>(lead_in_) +
                              std::clamp(phase, 0.0, 1.0) * static_cast<double>(stride_samples_);
  const auto i = std::min(static_cast<std::size_t>(at), points_.size() - 2);
  const double u = at - static_cast<double>(i);
  for (std::size_t j = 0; j < shift_x_.size(); ++j) {
    const double jx = shift_x_[j][i] + (shift_x_[j][i + 1] - shift_x_[j][i]) * u;
    const double jy = shift_y_[j][i] + (shift_y_[j][i + 1] - shift_y_[j][i]) * u;
    change[j] = jx * dx + jy * dy;
  }
}

GaitPoint GaitMotion::planned(double phase) const noexcept {
  return point_at(static_cast<double>(lead_in_) + phase * static_cast<double>(stride_samples_));
}

GaitPoint GaitMotion::planned_lead_in(double time) const noexcept {
  return point_at(time / dt_);
}

}  // namespace jointd::motion
