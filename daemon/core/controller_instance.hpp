// One controller of one joint: the plugin's instance, its lifecycle, and the wait-free hand-off of
// runtime parameters to the RT thread (a triple buffer, acknowledged with the tick at which the
// new values took effect).
#pragma once

#include <jointd/controller_abi.h>
#include <jointd/rt/triple_buffer.hpp>

#include <array>
#include <cstdint>
#include <span>
#include <string>
#include <vector>

namespace jointd::core {

struct ParamBlock {
  std::array<double, JOINTD_MAX_PARAMS> values{};
};

class ControllerInstance {
 public:
  // create + configure; throws std::runtime_error naming joint, controller and the plugin's reason.
  ControllerInstance(const jointd_controller_descriptor& descriptor, const std::string& joint,
                     double period_s, std::span<const double> params);
  ~ControllerInstance();
  ControllerInstance(const ControllerInstance&) = delete;
  ControllerInstance& operator=(const ControllerInstance&) = delete;

  void activate();
  void deactivate();

  // Off-RT: publish new runtime values (already validated); returns their generation.
  std::uint64_t publish_params(std::span<const double> values);
  rt::Acknowledgement params_acknowledged() const noexcept { return params_.acknowledged(); }
  // The values last published (what the RT side runs once acknowledged).
  std::span<const double> params() const noexcept {
    return std::span(published_.values.data(), descriptor_->param_count);
  }

  // [RT] Apply parameters published since the last tick, then run the controller.
  void update(jointd_joint_signals& io, std::uint64_t tick) noexcept {
    if (params_.fetch()) {
      descriptor_->set_params(self_, params_.current().values.data());
      params_.acknowledge(tick);
    }
    descriptor_->update(self_, &io);
  }

  const jointd_controller_descriptor& descriptor() const noexcept { return *descriptor_; }
  const jointd_learner_ops* learner() const noexcept { return descriptor_->learner; }
  void* handle() const noexcept { return self_; }
  bool runs_in_joint_loop() const noexcept { return descriptor_->rate == JOINTD_RATE_JOINT; }

 private:
  const jointd_controller_descriptor* descriptor_;
  void* self_ = nullptr;
  bool active_ = false;
  ParamBlock published_;
  rt::TripleBuffer<ParamBlock> params_;
};

}  // namespace jointd::core
