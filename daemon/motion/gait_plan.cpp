#include "motion/gait_plan.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace jointd::motion {

namespace {

using Vec4 = std::array<double, 4>;
using Mat4 = std::array<Vec4, 4>;

Mat4 transpose(const Mat4& m) {
  Mat4 t{};
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) t[i][k] = m[k][i];
  return t;
}

Mat4 multiply(const Mat4& a, const Mat4& b) {
  Mat4 c{};
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 4; ++j) c[i][k] += a[i][j] * b[j][k];
  return c;
}

Vec4 times(const Mat4& m, const Vec4& v) {
  Vec4 out{};
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 4; ++j) out[i] += m[i][j] * v[j];
  return out;
}

double dot(const Vec4& a, const Vec4& b) {
  return a[0] * b[0] + a[1] * b[1] + a[2] * b[2] + a[3] * b[3];
}

// Smooth 0 -> 1 with zero velocity and acceleration at both ends.
double quintic(double s) {
  return s * s * s * (10 + s * (-15 + 6 * s));
}

}  // namespace

// The augmented system of Katayama's preview servo: (sum of ZMP errors, x), jerk in.
PreviewController::PreviewController(double com_height, double gravity, double dt,
                                     std::size_t preview_samples, double zmp_weight)
    : dt_(dt), height_over_g_(com_height / gravity) {
  const double h = height_over_g_;
  const double a[3][3] = {{1, dt, dt * dt / 2}, {0, 1, dt}, {0, 0, 1}};
  const double b[3] = {dt * dt * dt / 6, dt * dt / 2, dt};
  const double c[3] = {1, 0, -h};
  Mat4 A{};
  Vec4 B{};
  A[0][0] = 1;
  for (int k = 0; k < 3; ++k) {
    for (int j = 0; j < 3; ++j) A[0][k + 1] += c[j] * a[j][k];
    for (int i = 0; i < 3; ++i) A[i + 1][k + 1] = a[i][k];
    B[0] += c[k] * b[k];
    B[k + 1] = b[k];
  }
  const double r = 1 / zmp_weight;  // Q = 1 on the error
  Mat4 P{};
  P[0][0] = 1;
  const Mat4 At = transpose(A);
  bool converged = false;
  for (int iteration = 0; iteration < 100000 && !converged; ++iteration) {
    const Vec4 PB = times(P, B);
    const double s = r + dot(B, PB);
    const Vec4 BtPA = times(At, PB);  // (B' P A)' = A' P B
    Mat4 next = multiply(At, multiply(P, A));
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 4; ++k) next[i][k] -= BtPA[i] * BtPA[k] / s;
    next[0][0] += 1;
    double change = 0, size = 0;
    for (int i = 0; i < 4; ++i)
      for (int k = 0; k < 4; ++k) {
        change = std::max(change, std::abs(next[i][k] - P[i][k]));
        size = std::max(size, std::abs(next[i][k]));
      }
    P = next;
    converged = change <= 1e-13 * size;
  }
  if (!converged) throw std::runtime_error("the preview's Riccati equation did not converge");
  const Vec4 PB = times(P, B);
  const double s = r + dot(B, PB);
  const Vec4 K = [&] {
    Vec4 k = times(At, PB);
    for (double& v : k) v /= s;
    return k;
  }();
  integral_gain_ = K[0];
  state_gain_ = {K[1], K[2], K[3]};
  // Closed loop Ac = A - B K; X_1 = -Ac' P I, G(1) = -Gi, G(j) = B' X_(j-1) / s, X_j = Ac' X_(j-1).
  Mat4 Ac = A;
  for (int i = 0; i < 4; ++i)
    for (int k = 0; k < 4; ++k) Ac[i][k] -= B[i] * K[k];
  const Mat4 Act = transpose(Ac);
  Vec4 X = times(Act, Vec4{P[0][0], P[1][0], P[2][0], P[3][0]});
  for (double& v : X) v = -v;
  preview_gain_.push_back(-integral_gain_);
  for (std::size_t j = 1; j < preview_samples; ++j) {
    preview_gain_.push_back(dot(B, X) / s);
    X = times(Act, X);
  }
}

void PreviewController::track(const std::vector<double>& zmp,
                              std::vector<PreviewState>& states) const {
  if (zmp.empty()) throw std::invalid_argument("the ZMP reference is empty");
  track(zmp, PreviewState{{zmp[0], 0, 0}, 0}, states);
}

void PreviewController::track(const std::vector<double>& zmp, PreviewState start,
                              std::vector<PreviewState>& states) const {
  const std::size_t ahead = preview_gain_.size();
  if (zmp.size() <= ahead)
    throw std::invalid_argument("the ZMP reference is shorter than the preview");
  const std::size_t n = zmp.size() - ahead;
  states.assign(n, {});
  std::array<double, 3> x = start.com;
  double error_sum = start.error_sum;
  for (std::size_t i = 0; i < n; ++i) {
    states[i] = {x, error_sum};
    error_sum += zmp_of(x) - zmp[i];
    double u = -integral_gain_ * error_sum;
    for (int k = 0; k < 3; ++k) u -= state_gain_[k] * x[k];
    for (std::size_t j = 0; j < ahead; ++j) u -= preview_gain_[j] * zmp[i + j + 1];
    const double dt = dt_;
    x = {x[0] + dt * x[1] + dt * dt / 2 * x[2] + dt * dt * dt / 6 * u,
         x[1] + dt * x[2] + dt * dt / 2 * u, x[2] + dt * u};
  }
}

namespace {

// Where the feet are: step k stands on the foot at k L and lands the other at (k + 1) L; the
// first two steps swing from beside the stance foot, every later one from a step behind it. The
// `closing` step (a stop's) lands it beside the stance foot instead, and no step follows.
struct Footsteps {
  const GaitParameters& p;
  double ankle_height;
  std::size_t closing = std::numeric_limits<std::size_t>::max();

  double start_of(std::size_t step) const {
    return p.standing + static_cast<double>(step) * p.step_period;
  }
  // The ankle of the foot on `left` at `time`.
  Vec3 foot(bool left, double time) const {
    const double y = (left ? 0.5 : -0.5) * p.step_width;
    if (time < p.standing) return {0, y, ankle_height};
    const auto step = static_cast<std::size_t>((time - p.standing) / p.step_period);
    const double length = p.step_length;
    if (step > closing) return {static_cast<double>(closing) * length, y, ankle_height};
    const bool swings = (step % 2 == 0) == left;  // the left foot swings in the even steps
    if (!swings) return {static_cast<double>(step) * length, y, ankle_height};
    const double from = step < 2 ? 0.0 : static_cast<double>(step - 1) * length;
    const double to = static_cast<double>(step == closing ? step : step + 1) * length;
    const double lift_off = start_of(step) + p.double_support * p.step_period;
    const double s = std::clamp((time - lift_off) / (start_of(step + 1) - lift_off), 0.0, 1.0);
    const double bump = 64 * s * s * s * (1 - s) * (1 - s) * (1 - s);  // 1 at mid-swing
    return {from + (to - from) * quintic(s), y, ankle_height + p.lift * bump};
  }
};

// The feet and the planned ZMP at one time: under the stance foot's sole in single support, along
// a straight line from the last stance foot's in double support, between the feet while standing.
GaitSample planned_sample(const GaitParameters& p, const Footsteps& feet, Vec3 sole, double time) {
  GaitSample s;
  s.time = time;
  s.left = feet.foot(true, s.time);
  s.right = feet.foot(false, s.time);
  double x = sole.x, y = 0;
  if (s.time >= p.standing) {
    s.step = static_cast<std::size_t>((s.time - p.standing) / p.step_period);
  }
  if (s.time >= p.standing && s.step > feet.closing) {
    // After the closing step: from its stance foot's sole to the middle of both in one double
    // support, then there.
    const double u = std::min(
        (s.time - feet.start_of(feet.closing + 1)) / (p.double_support * p.step_period), 1.0);
    x = static_cast<double>(feet.closing) * p.step_length + sole.x;
    y = (feet.closing % 2 == 1 ? 0.5 : -0.5) * p.step_width * (1 - u);
  } else if (s.time >= p.standing) {
    const bool left_stands = s.step % 2 == 1;
    const double stance_x = static_cast<double>(s.step) * p.step_length + sole.x;
    const double stance_y = (left_stands ? 0.5 : -0.5) * p.step_width;
    const double prev_x = s.step == 0 ? sole.x : stance_x - p.step_length;
    const double prev_y = s.step == 0 ? 0.0 : -stance_y;
    const double u = (s.time - feet.start_of(s.step)) / (p.double_support * p.step_period);
    if (u < 1) {
      x = prev_x + (stance_x - prev_x) * u;
      y = prev_y + (stance_y - prev_y) * u;
    } else {
      x = stance_x;
      y = stance_y;
      s.support = left_stands ? 1 : 2;
    }
  }
  s.zmp_x = x;
  s.zmp_y = y;
  return s;
}

// The stride's end against its start, moved back by a stride: what the preview has not settled
// yet (position, velocity and acceleration, scaled to lengths by the step period).
double periodicity_error(const GaitParameters& p, const std::vector<PreviewState>& com_x,
                         const std::vector<PreviewState>& com_y, const GaitPlan& plan) {
  const std::size_t a = plan.lead_in, b = plan.lead_in + plan.stride;
  const double scales[3] = {1, p.step_period, p.step_period * p.step_period};
  double error = 0;
  for (int k = 0; k < 3; ++k) {
    const double dx = com_x[b].com[k] - com_x[a].com[k] - (k == 0 ? plan.stride_advance : 0.0);
    const double dy = com_y[b].com[k] - com_y[a].com[k];
    error = std::max(error, std::max(std::abs(dx), std::abs(dy)) * scales[k]);
  }
  return error;
}

// The stop steps from the stride's start (`walk`'s state at sample plan.lead_in, time `start`):
// the samples, their centre of mass by the same preview from that state, and how far the last is
// from rest over the feet's middle (position, velocity and acceleration as lengths, as above).
void plan_stop(const GaitParameters& p, const PreviewController& controller, Vec3 sole,
               double ankle_height, std::size_t preview, double start,
               const std::array<PreviewState, 2>& walk, GaitPlan& plan) {
  const std::size_t closing = 2 * static_cast<std::size_t>(p.start_strides);
  const Footsteps feet{p, ankle_height, closing};
  const double stand = feet.start_of(closing + 1) + p.double_support * p.step_period;
  const double end = stand + p.stop_standing;
  plan.stop = static_cast<std::size_t>(std::ceil((end - start) / plan.dt - 1e-9));
  const std::size_t planned = plan.stop + 2;
  std::vector<double> zmp_x, zmp_y;
  std::vector<GaitSample> samples;
  for (std::size_t i = 0; i < planned + preview; ++i) {
    GaitSample s = planned_sample(p, feet, sole, start + static_cast<double>(i) * plan.dt);
    s.stabilised = 1 - quintic(std::clamp((s.time - stand) / (end - stand), 0.0, 1.0));
    zmp_x.push_back(s.zmp_x);
    zmp_y.push_back(s.zmp_y);
    samples.push_back(s);
  }
  std::vector<PreviewState> com_x, com_y;
  controller.track(zmp_x, walk[0], com_x);
  controller.track(zmp_y, walk[1], com_y);
  samples.resize(planned);
  for (std::size_t i = 0; i < planned; ++i) {
    samples[i].com_x = com_x[i].com[0];
    samples[i].com_y = com_y[i].com[0];
  }
  const double scales[3] = {1, p.step_period, p.step_period * p.step_period};
  const double rest_x = static_cast<double>(closing) * p.step_length + sole.x;
  for (int k = 0; k < 3; ++k) {
    const double dx = com_x[plan.stop].com[k] - (k == 0 ? rest_x : 0.0);
    const double dy = com_y[plan.stop].com[k];
    plan.stop_rest_error =
        std::max(plan.stop_rest_error, std::max(std::abs(dx), std::abs(dy)) * scales[k]);
  }
  plan.stop_samples = std::move(samples);
}

}  // namespace

GaitPlan plan_gait(const GaitParameters& p, double com_height, double gravity, Vec3 sole,
                   double ankle_height) {
  GaitPlan plan;
  const double stride_s = 2 * p.step_period;
  plan.stride = static_cast<std::size_t>(std::lround(stride_s / 0.01));
  plan.dt = stride_s / static_cast<double>(plan.stride);
  const std::size_t first_stride_step = 2 * static_cast<std::size_t>(p.start_strides);
  const Footsteps feet{p, ankle_height};
  const double stride_start =
      feet.start_of(first_stride_step) + 0.5 * p.double_support * p.step_period;
  plan.lead_in = static_cast<std::size_t>(std::ceil(stride_start / plan.dt - 1e-9));
  const double origin = stride_start - static_cast<double>(plan.lead_in) * plan.dt;
  const auto preview = static_cast<std::size_t>(std::lround(p.preview / plan.dt));
  const std::size_t planned = plan.lead_in + plan.stride + 1;
  std::vector<double> zmp_x, zmp_y;
  std::vector<GaitSample> samples;
  for (std::size_t i = 0; i < planned + preview; ++i) {
    const GaitSample s = planned_sample(p, feet, sole, origin + static_cast<double>(i) * plan.dt);
    zmp_x.push_back(s.zmp_x);
    zmp_y.push_back(s.zmp_y);
    samples.push_back(s);
  }
  const PreviewController controller(com_height, gravity, plan.dt, preview, p.zmp_weight);
  std::vector<PreviewState> com_x, com_y;
  controller.track(zmp_x, com_x);
  controller.track(zmp_y, com_y);
  samples.resize(planned);
  for (std::size_t i = 0; i < planned; ++i) {
    samples[i].com_x = com_x[i].com[0];
    samples[i].com_y = com_y[i].com[0];
  }
  plan.stride_advance = 2 * p.step_length;
  plan.periodicity_error = periodicity_error(p, com_x, com_y, plan);
  plan_stop(p, controller, sole, ankle_height, preview,
            origin + static_cast<double>(plan.lead_in) * plan.dt,
            {com_x[plan.lead_in], com_y[plan.lead_in]}, plan);
  plan.samples = std::move(samples);
  return plan;
}

}  // namespace jointd::motion
