// Foxglove's parameters (live/parameters.hpp) through the control socket's own methods: a get of
// every parameter is params.list, a get of names params.get, a set params.set, each a JSON-RPC
// request run by the one Dispatcher under a Session that names the Foxglove client. So the
// ranges, the runtime flag, the limits, the operator check and the audit line ("control: foxglove
// client 127.0.0.1:51234 params.set: knee fam.alpha 0.05 -> 0.1 from tick 755") are the
// socket's, not a copy of them.
//
// Names are <joint>.<controller>.<param> (params.list's joint, controller and param): the name
// `knee.fam.alpha` is params.get's {joints: "knee", param: "fam.alpha"}. Values: a double is a
// number typed float64, an int a whole number, a bool a JSON bool, an enum its choice's name.
//
// The Foxglove server's thread calls it while the control socket's thread calls the same
// dispatcher: the dispatcher serializes them (control/dispatcher.hpp), so ParamService still has
// one writer at a time, and neither thread waits for the RT thread (a set is polled until the RT
// thread acknowledged it).
#pragma once

#include <nlohmann/json.hpp>

#include <string>
#include <vector>

#include "control/dispatcher.hpp"
#include "live/parameters.hpp"

namespace jointd::app {

class FoxgloveParameters final : public live::ParameterStore {
 public:
  // `access`: operator with daemon.foxglove.parameters: write, read-only otherwise (the Foxglove
  // server refuses a set before it gets here; the dispatcher would too).
  FoxgloveParameters(control::Dispatcher& dispatcher, control::Access access);

  live::ParameterPoll get(const std::vector<std::string>& names,
                          const std::string& client) override;
  live::ParameterPoll set(const nlohmann::json& parameters, const std::string& client) override;

  // ParamService's entries ({joint, controller, param, value, text, type}: params.list's,
  // params.get's, a set's changes) as Foxglove Parameter objects.
  static nlohmann::json foxglove_parameters(const nlohmann::json& entries);

 private:
  struct Named;
  struct Setting;
  // The values of `names` by params.get; each problem with the name it belongs to.
  std::shared_ptr<Named> get_named(const std::vector<std::string>& names,
                                   const std::string& client);

  control::Dispatcher& dispatcher_;
  control::Access access_;
};

}  // namespace jointd::app
