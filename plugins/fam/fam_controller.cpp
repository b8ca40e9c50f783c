// The FAM as a jointd controller plugin: runs in the 50 Hz trajectory task and adds its position
// correction to the joint's signals. Parameters and their reasons: docs/fam.md.
#include <jointd/controller_plugin.hpp>
#include <jointd/delay_estimator.hpp>
#include <jointd/learned_state.hpp>
#include <jointd/param_decls.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "fam.hpp"

namespace jointd::fam {
namespace {

constexpr const char* kAlphaModes[] = {"per_update", "per_cycle", nullptr};
constexpr const char* kUpdateRules[] = {"every_active", "weighted", "max_only", nullptr};

constexpr double kMaxDelay = static_cast<double>(kMaxDelayTicks);
// The defaults are the paper's (section 4), the learning ones as Settings' member initialisers;
// the project's tuned values live in config/.
constexpr Settings kDefaults{};

constexpr auto kParams = plugin::declare_params({
    {"phase_sets", JOINTD_PARAM_INT, "", 2, 360, 36, "triangular sets on the motion phase axis",
     nullptr, 0},
    {"error_sets", JOINTD_PARAM_INT, "", 2, 128, 64, "triangular sets on the position error axis",
     nullptr, 0},
    {"error_range", JOINTD_PARAM_DOUBLE, "rad", 1e-4, 1.0, 0.1,
     "the error axis spans +-error_range; larger errors clamp to the end sets", nullptr, 0},
    {"alpha", JOINTD_PARAM_DOUBLE, "", 0, 10, kDefaults.alpha, "learning rate of dx += alpha * eps",
     nullptr, JOINTD_PARAM_RUNTIME},
    {"alpha_mode", JOINTD_PARAM_ENUM, "", 0, plugin::last_choice(kAlphaModes),
     static_cast<double>(kDefaults.alpha_mode),
     "per_update: the paper's alpha at each update; per_cycle: alpha per motion cycle", kAlphaModes,
     JOINTD_PARAM_RUNTIME},
    {"update_rule", JOINTD_PARAM_ENUM, "", 0, plugin::last_choice(kUpdateRules),
     static_cast<double>(kDefaults.rule),
     "every_active (paper), weighted by membership, or max_only", kUpdateRules,
     JOINTD_PARAM_RUNTIME},
    {"sensor_delay_ticks", JOINTD_PARAM_INT, "ticks", 0, kMaxDelay,
     static_cast<double>(kDefaults.sensor_delay_ticks),
     "activity queue 1: delay of the desired position to match the measured one", nullptr,
     JOINTD_PARAM_RUNTIME},
    {"actuator_delay_ticks", JOINTD_PARAM_INT, "ticks", 0, kMaxDelay,
     static_cast<double>(kDefaults.actuator_delay_ticks),
     "activity queues 2 and 3: errors are credited to the inputs this many ticks ago; auto: the "
     "loop's answer to the learned correction, cycle against cycle, at least the phase sets' "
     "spacing (12 until it is identified)",
     nullptr, JOINTD_PARAM_RUNTIME | JOINTD_PARAM_AUTO},
    {"leak", JOINTD_PARAM_DOUBLE, "", 0, 1, kDefaults.leak,
     "fraction of its value a learning cell forgets per update (0 = none)", nullptr,
     JOINTD_PARAM_RUNTIME},
    {"leak_repeat_ratio", JOINTD_PARAM_DOUBLE, "", 0, 10, kDefaults.leak_repeat_ratio,
     "the leak fades as the motion repeats: scaled by the error's cycle-to-cycle scatter over "
     "its level, divided by this (at most 1); 0 = the full leak always",
     nullptr, JOINTD_PARAM_RUNTIME},
    {"max_correction", JOINTD_PARAM_DOUBLE, "rad", 0, 1, kDefaults.max_correction,
     "bound of every table cell and of the output", nullptr,
     JOINTD_PARAM_RUNTIME | JOINTD_PARAM_LIMIT},
    {"learning", JOINTD_PARAM_BOOL, "", 0, 1, kDefaults.learning ? 1.0 : 0.0,
     "learn (1) or only apply the table (0)", nullptr, JOINTD_PARAM_RUNTIME},
});

constexpr std::size_t kPhaseSets = plugin::param_index(kParams, "phase_sets");
constexpr std::size_t kErrorSets = plugin::param_index(kParams, "error_sets");
constexpr std::size_t kErrorRange = plugin::param_index(kParams, "error_range");
constexpr std::size_t kAlpha = plugin::param_index(kParams, "alpha");
constexpr std::size_t kAlphaMode = plugin::param_index(kParams, "alpha_mode");
constexpr std::size_t kUpdateRule = plugin::param_index(kParams, "update_rule");
constexpr std::size_t kSensorDelay = plugin::param_index(kParams, "sensor_delay_ticks");
constexpr std::size_t kActuatorDelay = plugin::param_index(kParams, "actuator_delay_ticks");
constexpr std::size_t kLeak = plugin::param_index(kParams, "leak");
constexpr std::size_t kLeakRepeatRatio = plugin::param_index(kParams, "leak_repeat_ratio");
constexpr std::size_t kMaxCorrection = plugin::param_index(kParams, "max_correction");
constexpr std::size_t kLearning = plugin::param_index(kParams, "learning");

// The largest table the declared ranges allow is copied on the RT thread within its budget.
static_assert(static_cast<std::size_t>(kParams[kPhaseSets].max_value) *
                      static_cast<std::size_t>(kParams[kErrorSets].max_value) * sizeof(double) <=
                  learned::kMaxRtTableBytes,
              "phase_sets x error_sets at their maxima exceed the RT copy budget");

// settings_from casts a choice's index to its enumerator.
static_assert(plugin::choice_is(kAlphaModes, "per_update", AlphaMode::kPerUpdate));
static_assert(plugin::choice_is(kAlphaModes, "per_cycle", AlphaMode::kPerCycle));
static_assert(plugin::choice_is(kUpdateRules, "every_active", UpdateRule::kEveryActive));
static_assert(plugin::choice_is(kUpdateRules, "weighted", UpdateRule::kWeighted));
static_assert(plugin::choice_is(kUpdateRules, "max_only", UpdateRule::kMaxOnly));

Settings settings_from(std::span<const double> v) noexcept {
  Settings s;
  s.alpha = v[kAlpha];
  s.alpha_mode = static_cast<AlphaMode>(v[kAlphaMode]);
  s.rule = static_cast<UpdateRule>(v[kUpdateRule]);
  s.sensor_delay_ticks = static_cast<std::uint32_t>(v[kSensorDelay]);
  // auto (JOINTD_PARAM_AUTO_VALUE) is the controller's to fill in.
  s.actuator_delay_ticks = static_cast<std::uint32_t>(std::max(v[kActuatorDelay], 0.0));
  s.leak = v[kLeak];
  s.leak_repeat_ratio = v[kLeakRepeatRatio];
  s.max_correction = v[kMaxCorrection];
  s.learning = v[kLearning] != 0;
  return s;
}

class FamController : public learned::TableLearner<FamController> {
 public:
  static constexpr const char* kName = "fam";
  static constexpr const char* kSummary =
      "Fuzzy Associative Memory feed-forward: learns a phase x error table of position corrections";
  static constexpr jointd_rate kRate = JOINTD_RATE_TRAJECTORY;
  static std::span<const jointd_param_decl> params() { return kParams; }

  explicit FamController(const jointd_create_info& info)
      : joint_(info.joint_name), period_s_(info.period_s) {}

  std::string configure(std::span<const double> values) {
    learner_.emplace(static_cast<std::uint32_t>(values[kPhaseSets]),
                     static_cast<std::uint32_t>(values[kErrorSets]), values[kErrorRange]);
    set_params(values);
    size_checkpoint();
    return {};
  }
  void activate() {
    learner_->clear_history();
    delay_.restart();
  }
  void deactivate() {}
  void set_params(std::span<const double> values) noexcept {
    Settings settings = settings_from(values);
    delay_.set_auto(plugin::is_auto(kParams[kActuatorDelay], values[kActuatorDelay]));
    if (delay_.is_auto()) settings.actuator_delay_ticks = delay_.ticks();
    learner_->set(settings);
  }

  void update(jointd_joint_signals& io) noexcept {
    const bool moving = (io.flags & JOINTD_SIGNAL_MOTION_ACTIVE) != 0;
    const bool frozen = (io.flags & JOINTD_SIGNAL_LEARNING_FROZEN) != 0;
    Learner::Inputs in;
    in.phase = moving ? io.phase : 0.0;
    in.position_desired = io.position_desired;
    in.position_measured = io.position_measured;
    in.period_ticks = period_s_ > 0 ? io.motion_period_s / period_s_ : 0.0;
    in.cycle = io.motion_cycle;
    in.moving = moving;
    // An `auto` queue's floor is the spacing of the phase sets: a shorter queue leaves the table
    // worse on the crouch, where the ankles answer in 4 ticks and do best at 10-12 with 36 sets,
    // 6-8 with 72, 14-16 with 24 (docs/results.md, 14).
    if (delay_.is_auto()) {
      delay_.set_floor(static_cast<std::uint32_t>(
          std::lround(in.period_ticks / static_cast<double>(learner_->table().phase_sets()))));
    }
    delay_.observe(io);
    if (delay_.is_auto() && learner_->settings().actuator_delay_ticks != delay_.ticks()) {
      Settings settings = learner_->settings();
      settings.actuator_delay_ticks = delay_.ticks();
      learner_->set(settings);
    }
    in.learn = moving && !frozen;
    in.rate_scale = plugin::learning_rate_scale(io.flags);
    io.position_correction += learner_->step(in);
    // The loop's answer is measured to the table's feed-forward: the part of the correction that
    // follows the error (its error axis) is the error's effect, not its cause.
    if (delay_.is_auto()) delay_.applied(learner_->table().evaluate(in.phase, 0.0));
  }
  bool delay_estimate(jointd_delay_estimate& out) const noexcept { return delay_.report(out); }

  // The table's shape, cells and bookkeeping, for learned::TableLearner.
  learned::Shape shape() const noexcept {
    const Table& t = learner_->table();
    return learned::Shape{{t.phase_sets(), t.error_sets(), 0, 0}, {1.0, t.error_range(), 0, 0}};
  }
  const std::string& joint_name() const noexcept { return joint_; }
  std::span<double> cells() noexcept { return learner_->table().cells(); }
  std::span<const double> cells() const noexcept { return learner_->table().cells(); }
  std::uint64_t update_count() const noexcept { return learner_->counters().updates; }
  void set_update_count(std::uint64_t updates) noexcept { learner_->set_updates(updates); }
  // A roll-back (or a reset, an import) starts a new measurement: the cycle after a roll-back is
  // the supervisor's trial of whether the plant changed, and it is measured like the warm-up.
  void state_replaced() noexcept { delay_.restart(); }

 private:
  std::string joint_;
  double period_s_;
  std::optional<Learner> learner_;
  plugin::AutoDelay delay_{static_cast<std::uint32_t>(kParams[kActuatorDelay].default_value)};
};

}  // namespace
}  // namespace jointd::fam

JOINTD_EXPORT_CONTROLLER(jointd::fam::FamController)
