// params.list, params.get and params.set over the loop's controller instances. A change is
// checked by the parameter policy (loader/param_policy.hpp: type, range, runtime, a limit against
// its configured value) for every joint it names before any of them is published, then published
// through each controller's triple buffer and answered once the RT thread has acknowledged it,
// with the joint-loop tick from which it took effect.
//
// One caller at a time (the dispatcher serializes the control socket's and the live view's): the
// single writer of every parameter triple buffer.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <string_view>
#include <vector>

#include "control/dispatcher.hpp"
#include "core/control_loop.hpp"
#include "service/joint_selector.hpp"

namespace jointd::service {

class ParamService {
 public:
  // Takes each controller's current parameters as the configured ones.
  ParamService(core::ControlLoop& loop, const JointSelector& selector);

  control::Json list(const control::Params& params) const;
  control::Json get(const control::Params& params) const;
  control::Reply set(const control::Params& params);
  // The audit of an answered set: "knee fam.alpha 0.05 -> 0.1 from tick 755".
  static std::string audit(const control::Json& params, const control::Json& result);
  // Called with a set's `changes` once the RT thread applied them (on the caller's thread, from
  // its poll; it must not block): the live view tells Foxglove's parameter subscribers.
  void on_change(std::function<void(const control::Json& changes)> listener) {
    on_change_ = std::move(listener);
  }

 private:
  struct ParamRef {
    std::size_t joint = 0;
    core::ControllerInstance* stage = nullptr;
    std::size_t index = 0;  // in the controller's declared parameters
  };
  struct Change {
    ParamRef ref;
    std::vector<double> values;  // the stage's whole parameter vector with the new value
    double previous = 0;
  };

  // "PARAM" or "CONTROLLER.PARAM" on the selected joints.
  std::vector<ParamRef> find(const Selection& selection, std::string_view name) const;
  control::Json describe(const ParamRef& ref, bool with_declaration) const;
  Change checked_change(const ParamRef& ref, const control::Json& value) const;
  control::Reply publish(std::vector<Change> changes);

  core::ControlLoop& loop_;
  const JointSelector& selector_;
  std::map<const core::ControllerInstance*, std::vector<double>> configured_;
  std::function<void(const control::Json& changes)> on_change_;
};

}  // namespace jointd::service
