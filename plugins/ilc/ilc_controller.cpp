// The ILC as a jointd controller plugin: runs in the 50 Hz trajectory task, learns once per motion
// cycle and adds its position correction to the joint's signals. Parameters and their reasons:
// docs/ilc.md.
#include <jointd/controller_plugin.hpp>
#include <jointd/delay_estimator.hpp>
#include <jointd/learned_state.hpp>
#include <jointd/param_decls.hpp>

#include <algorithm>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "ilc.hpp"

namespace jointd::ilc {
namespace {

constexpr double kMaxDelay = static_cast<double>(kMaxDelayTicks);
// Above 1 a cycle's update overshoots the error it corrects even on a plant of unit gain and
// perfect lead; the declared range is the hard limit, checked before every configure. The
// supervisor's robot test builds a copy of this plugin with the limit lifted, to inject a
// divergence no configuration can (tests/daemon/CMakeLists.txt).
#ifndef JOINTD_ILC_TEST_LEARNING_GAIN_LIMIT
constexpr double kMaxLearningGain = 1.0;
#else
constexpr double kMaxLearningGain = JOINTD_ILC_TEST_LEARNING_GAIN_LIMIT;
#endif

// The learning defaults are Settings' member initialisers.
constexpr Settings kDefaults{};

constexpr auto kParams = plugin::declare_params({
    {"nodes", JOINTD_PARAM_INT, "", kMinNodes, 720, 72,
     "phase nodes of the table (triangular memberships over the wrapping phase)", nullptr, 0},
    {"harmonics", JOINTD_PARAM_INT, "", 0, kMaxHarmonics, static_cast<double>(kDefaults.harmonics),
     "Q keeps Fourier harmonics 0..harmonics of the table per cycle", nullptr,
     JOINTD_PARAM_RUNTIME},
    {"learning_gain", JOINTD_PARAM_DOUBLE, "", 0, kMaxLearningGain, kDefaults.learning_gain,
     "L of u += L * e(phase + lead), per cycle", nullptr, JOINTD_PARAM_RUNTIME},
    {"lead_ticks", JOINTD_PARAM_INT, "ticks", 0, kMaxDelay,
     static_cast<double>(kDefaults.lead_ticks),
     "the error is read this far ahead of the node it corrects (actuator delay); auto: the "
     "loop's answer to the learned correction, cycle against cycle (12 until it is identified)",
     nullptr, JOINTD_PARAM_RUNTIME | JOINTD_PARAM_AUTO},
    {"sensor_delay_ticks", JOINTD_PARAM_INT, "ticks", 0, kMaxDelay,
     static_cast<double>(kDefaults.sensor_delay_ticks),
     "delay of the desired position to match the measured one (as FAM's queue 1)", nullptr,
     JOINTD_PARAM_RUNTIME},
    {"max_correction", JOINTD_PARAM_DOUBLE, "rad", 0, 1, kDefaults.max_correction,
     "bound of every node and of the output", nullptr, JOINTD_PARAM_RUNTIME | JOINTD_PARAM_LIMIT},
    {"rate_limit", JOINTD_PARAM_DOUBLE, "rad", 0, 1, kDefaults.rate_limit,
     "bound of a node's change per cycle", nullptr, JOINTD_PARAM_RUNTIME | JOINTD_PARAM_LIMIT},
    {"learning", JOINTD_PARAM_BOOL, "", 0, 1, kDefaults.learning ? 1.0 : 0.0,
     "learn (1) or only apply the table (0)", nullptr, JOINTD_PARAM_RUNTIME},
});

constexpr std::size_t kNodes = plugin::param_index(kParams, "nodes");
constexpr std::size_t kHarmonics = plugin::param_index(kParams, "harmonics");
constexpr std::size_t kLearningGain = plugin::param_index(kParams, "learning_gain");
constexpr std::size_t kLeadTicks = plugin::param_index(kParams, "lead_ticks");
constexpr std::size_t kSensorDelay = plugin::param_index(kParams, "sensor_delay_ticks");
constexpr std::size_t kMaxCorrection = plugin::param_index(kParams, "max_correction");
constexpr std::size_t kRateLimit = plugin::param_index(kParams, "rate_limit");
constexpr std::size_t kLearning = plugin::param_index(kParams, "learning");

// The largest table the declared range allows is copied on the RT thread within its budget.
static_assert(static_cast<std::size_t>(kParams[kNodes].max_value) * sizeof(double) <=
                  learned::kMaxRtTableBytes,
              "nodes at its maximum exceeds the RT copy budget");

Settings settings_from(std::span<const double> v) noexcept {
  Settings s;
  s.harmonics = static_cast<std::uint32_t>(v[kHarmonics]);
  s.learning_gain = v[kLearningGain];
  // auto (JOINTD_PARAM_AUTO_VALUE) is the controller's to fill in.
  s.lead_ticks = static_cast<std::uint32_t>(std::max(v[kLeadTicks], 0.0));
  s.sensor_delay_ticks = static_cast<std::uint32_t>(v[kSensorDelay]);
  s.max_correction = v[kMaxCorrection];
  s.rate_limit = v[kRateLimit];
  s.learning = v[kLearning] != 0;
  return s;
}

class IlcController : public learned::TableLearner<IlcController> {
 public:
  static constexpr const char* kName = "ilc";
  static constexpr const char* kSummary =
      "Iterative learning feed-forward: a phase table updated once per cycle, band-limited to low "
      "harmonics";
  static constexpr jointd_rate kRate = JOINTD_RATE_TRAJECTORY;
  static std::span<const jointd_param_decl> params() { return kParams; }

  explicit IlcController(const jointd_create_info& info)
      : joint_(info.joint_name), period_s_(info.period_s) {}

  std::string configure(std::span<const double> values) {
    learner_.emplace(static_cast<std::uint32_t>(values[kNodes]));
    set_params(values);
    size_checkpoint();
    return {};
  }
  void activate() {
    learner_->restart();
    delay_.restart();
  }
  void deactivate() {}
  void set_params(std::span<const double> values) noexcept {
    Settings settings = settings_from(values);
    delay_.set_auto(plugin::is_auto(kParams[kLeadTicks], values[kLeadTicks]));
    if (delay_.is_auto()) settings.lead_ticks = delay_.ticks();
    learner_->set(settings);
  }

  void update(jointd_joint_signals& io) noexcept {
    Learner::Inputs in;
    in.moving = (io.flags & JOINTD_SIGNAL_MOTION_ACTIVE) != 0;
    delay_.observe(io);
    if (delay_.is_auto() && learner_->settings().lead_ticks != delay_.ticks()) {
      Settings settings = learner_->settings();
      settings.lead_ticks = delay_.ticks();
      learner_->set(settings);
    }
    in.frozen = (io.flags & JOINTD_SIGNAL_LEARNING_FROZEN) != 0;
    in.phase = in.moving ? io.phase : 0.0;
    in.position_desired = io.position_desired;
    in.position_measured = io.position_measured;
    in.period_ticks = period_s_ > 0 ? io.motion_period_s / period_s_ : 0.0;
    in.cycle = io.motion_cycle;
    in.rate_scale = plugin::learning_rate_scale(io.flags);
    const double correction = learner_->step(in);
    delay_.applied(correction);
    io.position_correction += correction;
  }
  bool delay_estimate(jointd_delay_estimate& out) const noexcept { return delay_.report(out); }

  // The table's shape, cells and bookkeeping, for learned::TableLearner.
  learned::Shape shape() const noexcept {
    return learned::Shape{{learner_->nodes(), 0, 0, 0}, {1.0, 0, 0, 0}};
  }
  const std::string& joint_name() const noexcept { return joint_; }
  std::span<double> cells() noexcept { return learner_->table(); }
  std::span<const double> cells() const noexcept { return learner_->table(); }
  std::uint64_t update_count() const noexcept { return learner_->counters().updates; }
  void set_update_count(std::uint64_t updates) noexcept { learner_->set_updates(updates); }
  // The cycle in progress was accumulated under another table: it must not drive an update.
  // A roll-back (or a reset, an import) also starts a new measurement of the lead: the cycle after
  // a roll-back is the supervisor's trial of whether the plant changed.
  void state_replaced() noexcept {
    learner_->discard_cycle();
    delay_.restart();
  }

 private:
  std::string joint_;
  double period_s_;
  std::optional<Learner> learner_;
  plugin::AutoDelay delay_{static_cast<std::uint32_t>(kParams[kLeadTicks].default_value)};
};

}  // namespace
}  // namespace jointd::ilc

JOINTD_EXPORT_CONTROLLER(jointd::ilc::IlcController)
