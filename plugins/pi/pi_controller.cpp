// The PI velocity loop as a controller plugin: reads io.velocity_setpoint and
// io.velocity_measured at the 250 Hz joint rate and writes io.motor_command.
#include <jointd/controller_plugin.hpp>
#include <jointd/param_decls.hpp>

#include <span>
#include <sstream>
#include <string>

#include "pi_loop.hpp"
#include "pi_params.hpp"

namespace jointd::pi {
namespace {

class PiController {
 public:
  static constexpr const char* kName = "pi";
  static constexpr const char* kSummary =
      "PI velocity loop with output clamp, anti-windup and bumpless gain changes";
  static constexpr jointd_rate kRate = JOINTD_RATE_JOINT;
  static std::span<const jointd_param_decl> params() noexcept { return kPiParams; }

  explicit PiController(const jointd_create_info& info)
      : loop_(info.period_s, pi_settings_from(plugin::default_values(kPiParams))) {}

  std::string configure(std::span<const double> values) {
    if (!(loop_.period_s() > 0.0)) {
      std::ostringstream message;
      message << "pi: the task period must be positive, got " << loop_.period_s() << " s";
      return message.str();
    }
    loop_.set_settings(pi_settings_from(values));
    return {};
  }

  void activate() { loop_.reset(); }
  // Nothing to release: the daemon stops calling update, and activate clears the integral.
  void deactivate() {}

  // Every PI parameter is runtime, and the daemon has range-checked them already.
  void set_params(std::span<const double> values) noexcept {
    loop_.set_settings(pi_settings_from(values));
  }

  void update(jointd_joint_signals& io) noexcept {
    io.motor_command = loop_.update(io.velocity_setpoint, io.velocity_measured);
  }

 private:
  PiLoop loop_;
};

}  // namespace
}  // namespace jointd::pi

JOINTD_EXPORT_CONTROLLER(jointd::pi::PiController)
