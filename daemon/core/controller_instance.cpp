#include "core/controller_instance.hpp"

#include <algorithm>
#include <stdexcept>

namespace jointd::core {

namespace {
ParamBlock block_of(std::span<const double> values) {
  ParamBlock block;
  std::copy(values.begin(), values.end(), block.values.begin());
  return block;
}
}  // namespace

ControllerInstance::ControllerInstance(const jointd_controller_descriptor& descriptor,
                                       const std::string& joint, double period_s,
                                       std::span<const double> params)
    : descriptor_(&descriptor), published_(block_of(params)), params_(published_) {
  const jointd_create_info info{joint.c_str(), period_s};
  self_ = descriptor.create(&info);
  if (self_ == nullptr) {
    throw std::runtime_error("joint " + joint + ": controller " + descriptor.name +
                             " could not be created");
  }
  char reason[512] = {};
  if (descriptor.configure(self_, published_.values.data(), reason, sizeof reason) != 0) {
    descriptor.destroy(self_);
    throw std::runtime_error("joint " + joint + ": controller " + descriptor.name +
                             " refused its configuration: " + reason);
  }
}

ControllerInstance::~ControllerInstance() {
  deactivate();
  descriptor_->destroy(self_);
}

void ControllerInstance::activate() {
  if (active_) return;
  descriptor_->activate(self_);
  active_ = true;
}

void ControllerInstance::deactivate() {
  if (!active_) return;
  descriptor_->deactivate(self_);
  active_ = false;
}

std::uint64_t ControllerInstance::publish_params(std::span<const double> values) {
  published_ = block_of(values);
  return params_.publish(published_);
}

}  // namespace jointd::core
