#include "motion/gait_motion.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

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

// The stride's velocity at phase 0, in rad per sample: where the stop steps start.
std::vector<double> stride_slope(const CyclicMotion& stride, double dt) {
  std::vector<double> position(stride.joints()), velocity(stride.joints());
  stride.sample(0.0, position, velocity);
  for (double& v : velocity) v *= dt;
  return velocity;
}

void require_samples(const GaitTables& tables, std::size_t samples, std::size_t joints,
                     const char* what) {
  bool fits = tables.points.size() == samples && tables.tracks.size() == joints &&
              tables.shift_x.size() == joints && tables.shift_y.size() == joints;
  for (std::size_t j = 0; fits && j < joints; ++j) {
    fits = tables.tracks[j].size() == samples && tables.shift_x[j].size() == samples &&
           tables.shift_y[j].size() == samples;
  }
  if (!fits) throw std::invalid_argument(std::string("a gait's ") + what + " needs its samples");
}

}  // namespace

SampledTracks::SampledTracks(const std::vector<std::vector<double>>& tracks,
                             std::vector<double> first_slope, std::size_t length, double dt)
    : first_slope_(std::move(first_slope)), length_(length), dt_(dt) {
  if (length == 0 || first_slope_.size() != tracks.size())
    throw std::invalid_argument("a sampled track needs a sample and a slope per joint");
  for (const std::vector<double>& track : tracks) {
    if (track.size() < length + 2) throw std::invalid_argument("a sampled track is too short");
    tracks_.emplace_back(track.begin(), track.begin() + static_cast<std::ptrdiff_t>(length + 2));
  }
}

// Continuous in position and velocity, into the next table's samples at its end.
void SampledTracks::sample(double time, std::span<double> position,
                           std::span<double> velocity) const noexcept {
  const double at = std::clamp(time / dt_, 0.0, static_cast<double>(length_));
  const auto i = std::min(static_cast<std::size_t>(at), length_ - 1);
  const double u = at - static_cast<double>(i);
  const double u2 = u * u, u3 = u2 * u;
  const double h00 = 2 * u3 - 3 * u2 + 1, h10 = u3 - 2 * u2 + u, h01 = 1 - h00, h11 = u3 - u2;
  const double d00 = 6 * u2 - 6 * u, d10 = 3 * u2 - 4 * u + 1, d11 = 3 * u2 - 2 * u;
  for (std::size_t j = 0; j < tracks_.size(); ++j) {
    const std::vector<double>& p = tracks_[j];
    const double m0 = i == 0 ? first_slope_[j] : 0.5 * (p[i + 1] - p[i - 1]);
    const double m1 = 0.5 * (p[i + 2] - p[i]);
    position[j] = h00 * p[i] + h10 * m0 + h01 * p[i + 1] + h11 * m1;
    velocity[j] = (d00 * (p[i] - p[i + 1]) + d10 * m0 + d11 * m1) / dt_;
  }
}

GaitMotion::GaitMotion(const GaitTables& walk, const GaitTables& stop, std::size_t lead_in,
                       std::size_t stride, std::size_t stop_samples, double dt, GaitRestart restart)
    : CyclicMotion(walk.tracks.size(), static_cast<double>(stride) * dt),
      stride_(stride_paths(walk.tracks, lead_in, stride), static_cast<double>(stride) * dt),
      // The lead-in starts standing still.
      lead_in_(walk.tracks, std::vector<double>(walk.tracks.size(), 0.0), lead_in, dt),
      lead_out_(stop.tracks, stride_slope(stride_, dt), stop_samples, dt),
      points_(walk.points),
      shift_x_(walk.shift_x),
      shift_y_(walk.shift_y),
      lead_in_samples_(lead_in),
      stride_samples_(stride),
      walk_last_(lead_in + stride),
      stop_samples_(stop_samples),
      dt_(dt),
      pendulum_frequency_(walk.pendulum_frequency),
      restart_(std::move(restart)) {
  require_samples(walk, lead_in + stride + 1, joints_, "plan");
  require_samples(stop, stop_samples + 2, joints_, "stop");
  points_.insert(points_.end(), stop.points.begin(), stop.points.end());
  for (std::size_t j = 0; j < joints_; ++j) {
    shift_x_[j].insert(shift_x_[j].end(), stop.shift_x[j].begin(), stop.shift_x[j].end());
    shift_y_[j].insert(shift_y_[j].end(), stop.shift_y[j].begin(), stop.shift_y[j].end());
  }
}

void GaitMotion::sample(double phase, std::span<double> position,
                        std::span<double> velocity) const noexcept {
  stride_.sample(phase, position, velocity);
}

void GaitMotion::sample_acceleration(double phase, std::span<double> acceleration) const noexcept {
  stride_.sample_acceleration(phase, acceleration);
}

GaitPoint GaitMotion::point_at(double sample, std::size_t first, std::size_t last) const noexcept {
  const double at = std::clamp(sample, static_cast<double>(first), static_cast<double>(last));
  const auto i = std::min(static_cast<std::size_t>(at), last - 1);
  const double u = at - static_cast<double>(i);
  const GaitPoint& a = points_[i];
  const GaitPoint& b = points_[i + 1];
  GaitPoint out = u < 0.5 ? a : b;
  out.zmp_x = a.zmp_x + (b.zmp_x - a.zmp_x) * u;
  out.zmp_y = a.zmp_y + (b.zmp_y - a.zmp_y) * u;
  out.step = a.step + (b.step - a.step) * u;
  out.stabilised = a.stabilised + (b.stabilised - a.stabilised) * u;
  out.com_from_left_x = a.com_from_left_x + (b.com_from_left_x - a.com_from_left_x) * u;
  out.com_from_left_y = a.com_from_left_y + (b.com_from_left_y - a.com_from_left_y) * u;
  out.com_from_right_x = a.com_from_right_x + (b.com_from_right_x - a.com_from_right_x) * u;
  out.com_from_right_y = a.com_from_right_y + (b.com_from_right_y - a.com_from_right_y) * u;
  return out;
}

void GaitMotion::shift(const Setpoints& setpoints, double dx, double dy,
                       std::span<double> change) const noexcept {
  const std::size_t stop_first = walk_last_ + 1;
  const double at =
      setpoints.lead_out >= 0
          ? static_cast<double>(stop_first) +
                std::min(setpoints.lead_out / dt_, static_cast<double>(stop_samples_))
      : setpoints.lead_in >= 0
          ? std::min(setpoints.lead_in / dt_, static_cast<double>(lead_in_samples_))
          : static_cast<double>(lead_in_samples_) +
                std::clamp(setpoints.phase, 0.0, 1.0) * static_cast<double>(stride_samples_);
  const std::size_t last = setpoints.lead_out >= 0 ? points_.size() - 1 : walk_last_;
  const auto i = std::min(static_cast<std::size_t>(at), last - 1);
  const double u = at - static_cast<double>(i);
  for (std::size_t j = 0; j < shift_x_.size(); ++j) {
    const double jx = shift_x_[j][i] + (shift_x_[j][i + 1] - shift_x_[j][i]) * u;
    const double jy = shift_y_[j][i] + (shift_y_[j][i + 1] - shift_y_[j][i]) * u;
    change[j] = jx * dx + jy * dy;
  }
}

GaitPoint GaitMotion::planned(double phase) const noexcept {
  return point_at(
      static_cast<double>(lead_in_samples_) + phase * static_cast<double>(stride_samples_), 0,
      walk_last_);
}

GaitPoint GaitMotion::planned(const Setpoints& at) const noexcept {
  if (at.lead_out >= 0) {
    return point_at(static_cast<double>(walk_last_ + 1) + at.lead_out / dt_, walk_last_ + 1,
                    points_.size() - 1);
  }
  if (at.lead_in >= 0) return point_at(at.lead_in / dt_, 0, walk_last_);
  return planned(at.phase);
}

}  // namespace jointd::motion
