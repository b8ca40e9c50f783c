// The ILC plugin loaded from the build tree and driven through the C ABI the way the daemon drives
// it, on a synthetic joint that follows the commanded position one tick late and is pushed off by
// a cyclic disturbance: measured = desired + correction(one tick ago) - disturbance(phase).
#pragma once

#include <gtest/gtest.h>
#include <jointd/controller_abi.h>
#include <jointd/learned_state.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <cstring>
#include <filesystem>
#include <numbers>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "params.hpp"
#include "plugin_loader.hpp"

namespace jointd::test {

inline const loader::ControllerPlugin& ilc_plugin() {
  static const loader::ControllerPlugin plugin = [] {
    const std::array dirs{std::filesystem::path(JOINTD_PLUGIN_BUILD_DIR)};
    return loader::load_controller_plugin_by_name("ilc", dirs);
  }();
  return plugin;
}

class IlcInstance {
 public:
  static constexpr double kTaskPeriod = 0.02;   // s, the trajectory task
  static constexpr double kMotionPeriod = 2.0;  // s
  static constexpr std::size_t kTicksPerCycle = 100;

  // Defaults with `overrides` (name, value) applied; the lead covers the joint's one tick.
  explicit IlcInstance(std::vector<std::pair<std::string, double>> overrides = {},
                       std::string joint = "l_knee_pitch")
      : joint_(std::move(joint)), values_(loader::default_param_values(d())) {
    overrides.insert(overrides.begin(), {"lead_ticks", 1.0});
    for (const auto& [name, value] : overrides) {
      const std::string problem = loader::set_param(d(), values_, name, value);
      EXPECT_EQ(problem, "");
    }
    const jointd_create_info info{joint_.c_str(), kTaskPeriod};
    self_ = d().create(&info);
    std::array<char, 256> err{};
    configure_result_ = d().configure(self_, values_.data(), err.data(), err.size());
    configure_error_ = err.data();
    if (configure_result_ == 0) d().activate(self_);
  }
  ~IlcInstance() { d().destroy(self_); }
  IlcInstance(const IlcInstance&) = delete;
  IlcInstance& operator=(const IlcInstance&) = delete;

  static const jointd_controller_descriptor& d() { return ilc_plugin().descriptor(); }
  const jointd_learner_ops& ops() const { return *d().learner; }
  void* self() const { return self_; }
  int configure_result() const { return configure_result_; }
  const std::string& configure_error() const { return configure_error_; }

  static double disturbance(double phase) {
    return 0.01 + 0.02 * std::sin(2 * std::numbers::pi * phase);
  }
  double phase() const { return double(tick_ % kTicksPerCycle) / kTicksPerCycle; }
  std::uint64_t cycle() const { return tick_ / kTicksPerCycle; }

  // One trajectory tick; returns the plugin's correction.
  double tick(std::uint32_t flags = JOINTD_SIGNAL_MOTION_ACTIVE) {
    io_.phase = phase();
    io_.motion_period_s = kMotionPeriod;
    io_.motion_cycle = cycle();
    io_.position_desired = 0.3 * std::sin(2 * std::numbers::pi * io_.phase);
    io_.position_measured = io_.position_desired + last_correction_ - disturbance(io_.phase);
    io_.flags = flags;
    io_.position_correction = 0;
    d().update(self_, &io_);
    last_correction_ = io_.position_correction;
    ++tick_;
    return last_correction_;
  }
  // Runs until `cycles` more cycle ends have been processed, each in the first tick of the next
  // cycle, where the plugin learns: afterwards the state is the one just after an update.
  void run_cycles(int cycles, std::uint32_t flags = JOINTD_SIGNAL_MOTION_ACTIVE) {
    for (int i = 0; i < cycles; ++i) {
      const std::size_t started = (tick_ + kTicksPerCycle - 1) / kTicksPerCycle;
      const std::size_t next_start = std::max<std::size_t>(1, started) * kTicksPerCycle;
      while (tick_ <= next_start) tick(flags);
    }
  }
  std::size_t ticks_done() const { return tick_; }
  // Skips the clock forward without running the controller (a missed stretch of motion).
  void skip_ticks(std::size_t ticks) { tick_ += ticks; }

  std::vector<std::byte> export_blob() const {
    std::vector<std::byte> blob(ops().state_size(self_));
    EXPECT_EQ(ops().export_state(self_, blob.data(), blob.size()), 0);
    return blob;
  }
  // The node table, read through export_state.
  std::vector<double> table() const {
    const std::vector<std::byte> blob = export_blob();
    std::vector<double> cells((blob.size() - sizeof(learned::Header)) / sizeof(double));
    std::memcpy(cells.data(), blob.data() + sizeof(learned::Header), cells.size() * sizeof(double));
    return cells;
  }

  void set(std::string_view name, double value) {
    EXPECT_EQ(loader::set_param(d(), values_, name, value, loader::ParamChange::kWhileActive), "");
    d().set_params(self_, values_.data());
  }

 private:
  std::string joint_;
  std::vector<double> values_;
  void* self_ = nullptr;
  int configure_result_ = -1;
  std::string configure_error_;
  jointd_joint_signals io_{};
  std::size_t tick_ = 0;
  double last_correction_ = 0;
};

}  // namespace jointd::test
