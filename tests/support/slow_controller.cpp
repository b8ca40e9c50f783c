// A trajectory-rate controller that only takes time: each update spins for `busy_us` on
// CLOCK_MONOTONIC and leaves the joint's signals as they are (no correction). The tests put it in
// a joint's stack to make a stage slow on purpose (the stage timing's budgets, their counts and
// their log lines). Built into a folder of its own, never installed.
#include <jointd/controller_plugin.hpp>
#include <jointd/param_decls.hpp>

#include <chrono>
#include <span>
#include <string>

namespace jointd::test {
namespace {

inline constexpr auto kSlowParams = plugin::declare_params({
    {"busy_us", JOINTD_PARAM_DOUBLE, "us", 0.0, 100000.0, 0.0, "time each update spins", nullptr,
     JOINTD_PARAM_RUNTIME},
});
inline constexpr std::size_t kBusy = plugin::param_index(kSlowParams, "busy_us");

class SlowController {
 public:
  static constexpr const char* kName = "slow";
  static constexpr const char* kSummary = "takes busy_us per update and does nothing (tests only)";
  static constexpr jointd_rate kRate = JOINTD_RATE_TRAJECTORY;
  static std::span<const jointd_param_decl> params() noexcept { return kSlowParams; }

  explicit SlowController(const jointd_create_info&) {}
  std::string configure(std::span<const double> values) {
    set_params(values);
    return {};
  }
  void activate() {}
  void deactivate() {}
  void set_params(std::span<const double> values) noexcept {
    busy_ = std::chrono::nanoseconds(static_cast<std::int64_t>(values[kBusy] * 1e3));
  }
  void update(jointd_joint_signals&) noexcept {
    const auto until = std::chrono::steady_clock::now() + busy_;
    while (std::chrono::steady_clock::now() < until) {
    }
  }

 private:
  std::chrono::nanoseconds busy_{0};
};

}  // namespace
}  // namespace jointd::test

JOINTD_EXPORT_CONTROLLER(jointd::test::SlowController)
