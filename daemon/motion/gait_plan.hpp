// The walking pattern of a gait motion (docs/motions.md, "Gait"): a footstep plan, the centre of
// mass from ZMP preview control on the linear inverted pendulum (Kajita et al. 2003, "Biped
// walking pattern generation by using preview control of zero-moment point", with the integral
// action of Katayama et al. 1985), and the swing feet's paths. Everything here runs when the
// motion is loaded, never on the RT path: it allocates and may throw.
//
// The plan's world: x forward, y to the left, z up, the origin on the floor midway between the
// feet where the robot stands before its first step. Step k (0, 1, ...) is a double support, in
// which the zero moment point moves from the last stance foot to this step's, then a single
// support on it while the other foot swings: the left foot swings in the even steps. The steady
// stride — one cycle of the motion — runs from the middle of step 2n's double support (n =
// `start_strides`) to the middle of step 2n + 2's; the plan before it is the motion's lead-in,
// from standing into the stride. The stop steps (the lead-out) leave the stride where each cycle
// ends: step 2n lands its swing foot beside the stance foot, the ZMP moves to the middle of both
// feet and the centre of mass comes to rest over it.
#pragma once

#include <jointd/settings/fields.hpp>

#include <array>
#include <cstddef>
#include <string>
#include <tuple>
#include <vector>

namespace jointd::motion {

// A gait motion file's parameters (besides `shape: gait` and `hold_deg`), declared once.
struct GaitParameters {
  std::string left_foot = "l_foot";
  std::string right_foot = "r_foot";
  double step_length = 0.08;
  double step_width = 0.13;
  double step_period = 0.6;
  double double_support = 0.2;
  double lift = 0.03;
  double pelvis_height = 0.74;
  int start_strides = 2;
  double standing = 1.0;
  double stop_standing = 1.5;
  double restart_standing = 2.0;
  double preview = 1.6;
  double zmp_weight = 1e6;  // of the ZMP error against the jerk's in the preview's cost

  static constexpr auto fields() {
    using S = GaitParameters;
    return std::tuple{
        settings::text("left_foot", &S::left_foot, "the left foot's link in the model"),
        settings::text("right_foot", &S::right_foot, "the right foot's link in the model"),
        settings::number("step_length_m", &S::step_length, 0, 0.5, "m",
                         "how far each step puts the swing foot ahead of the stance foot"),
        settings::number("step_width_m", &S::step_width, 0, 0.5, "m",
                         "the distance between the feet's centre lines"),
        settings::number("step_period_s", &S::step_period, 0.2, 5, "s",
                         "one step; a stride (the motion's cycle) is two"),
        settings::number("double_support", &S::double_support, 0.05, 0.8, "",
                         "the share of a step both feet are on the ground"),
        settings::number("lift_m", &S::lift, 0, 0.2, "m", "how high the swing foot lifts"),
        settings::number("pelvis_height_m", &S::pelvis_height, 0.3, 2, "m",
                         "the pelvis's height above the floor while walking (kept constant)"),
        settings::number("start_strides", &S::start_strides, 1, 20, "",
                         "strides of the lead-in from standing into the steady stride"),
        settings::number("standing_s", &S::standing, 0, 10, "s",
                         "the lead-in's stand before the first step (the preview starts the "
                         "sway within it)"),
        settings::number("stop_standing_s", &S::stop_standing, 0.2, 10, "s",
                         "the stop's stand after its closing step, in which the centre of mass "
                         "comes to rest over the middle of the feet (then the posture is held)"),
        settings::number("restart_standing_s", &S::restart_standing, 0, 10, "s",
                         "the stop's hold's first seconds, in which hold_integral_per_s acts; a "
                         "start asked earlier plays the lead-in at their end"),
        settings::number("preview_s", &S::preview, 0.2, 5, "s",
                         "how far ahead the preview controller looks at the planned ZMP"),
        settings::number("zmp_weight", &S::zmp_weight, 1, 1e12, "",
                         "the preview's weight of the ZMP error against the jerk's (Q / R)"),
    };
  }
};

struct Vec3 {
  double x = 0, y = 0, z = 0;
};

// The preview's state at one sample: the cart's (c, c', c'') and the sum of the ZMP errors before
// the sample's own.
struct PreviewState {
  std::array<double, 3> com{};
  double error_sum = 0;
};

// ZMP preview control of the cart-table model, x = (c, c', c''), jerk in, p = c - (z_c / g) c''
// out, with the optimal gains of the discrete Riccati equation solved at construction.
class PreviewController {
 public:
  // Throws std::runtime_error when the Riccati iteration does not converge.
  PreviewController(double com_height, double gravity, double dt, std::size_t preview_samples,
                    double zmp_weight);
  // The centre of mass that tracks `zmp` (one reference per sample, as many again ahead as the
  // preview takes: the last is held), from `start` (by default standing still at zmp[0]). Fills
  // states[i], the state at sample i.
  void track(const std::vector<double>& zmp, std::vector<PreviewState>& states) const;
  void track(const std::vector<double>& zmp, PreviewState start,
             std::vector<PreviewState>& states) const;
  // The ZMP of the cart-table model for a state.
  double zmp_of(const std::array<double, 3>& state) const noexcept {
    return state[0] - height_over_g_ * state[2];
  }

 private:
  double dt_;
  double height_over_g_;
  double integral_gain_ = 0;
  std::array<double, 3> state_gain_{};
  std::vector<double> preview_gain_;  // for the reference 1 .. N samples ahead
};

// One sample of the plan.
struct GaitSample {
  double time = 0;
  Vec3 left, right;             // ankles in the plan's world (m)
  double zmp_x = 0, zmp_y = 0;  // the planned ZMP
  double com_x = 0, com_y = 0;  // the centre of mass the preview gives
  int support = 0;              // 0 both feet, 1 left, 2 right
  std::size_t step = 0;         // the step it belongs to (the lead-in's stand: step 0)
  double stabilised = 1;  // the share of the stabiliser's shift it takes (the stop's stand: to 0)
};

struct GaitPlan {
  double dt = 0;
  std::size_t lead_in = 0;          // samples of the lead-in, the first of the stride follows
  std::size_t stride = 0;           // samples of the stride (one cycle)
  std::vector<GaitSample> samples;  // lead-in, then one stride (and its end, the next's start)
  double stride_advance = 0;        // m the stride moves the robot forward
  double periodicity_error = 0;     // m, the CoM state's mismatch over one stride
  // The stop steps from the stride's start (its sample 0 is samples[lead_in]): `stop` samples,
  // then two more at rest.
  std::size_t stop = 0;
  std::vector<GaitSample> stop_samples;
  double stop_rest_error = 0;  // m, the CoM state's distance from rest over the feet's middle
};

// The plan for `p`: `com_height` the centre of mass's over the floor, `sole` the sole's centre
// relative to the ankle (the planned ZMP of a foot), `ankle_height` the ankle over the floor.
GaitPlan plan_gait(const GaitParameters& p, double com_height, double gravity, Vec3 sole,
                   double ankle_height);

}  // namespace jointd::motion
