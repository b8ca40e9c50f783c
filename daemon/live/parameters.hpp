// The parameters behind Foxglove's `parameters` capability, as the Foxglove server asks for them.
// The daemon answers through the control socket's own methods and policy
// (app/foxglove_parameters.hpp); this room only knows Foxglove's side. Names are
// <joint>.<controller>.<param> (e.g. l_knee_pitch.fam.alpha), values Foxglove's Parameter objects
// ({name, value, type}).
//
// Every call comes from the server's thread and returns at once: the answer depends on the RT
// thread (a set takes effect at a tick), so the server polls it from its own timer and never
// waits.
#pragma once

#include <nlohmann/json.hpp>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace jointd::live {

struct ParameterAnswer {
  nlohmann::json parameters = nlohmann::json::array();  // Foxglove Parameter objects
  std::vector<std::string> problems;  // why a name or a value was refused, one status each
};

// Returns nullopt until the answer is ready; after that it is not called again. Dropping it
// unanswered (the client left) abandons the request; a set may still take effect.
using ParameterPoll = std::function<std::optional<ParameterAnswer>()>;

class ParameterStore {
 public:
  virtual ~ParameterStore() = default;
  // The values of `names` (empty: every parameter). `client` names the Foxglove client in the
  // log, e.g. "foxglove client 127.0.0.1:51234".
  virtual ParameterPoll get(const std::vector<std::string>& names, const std::string& client) = 0;
  // Sets the setParameters message's `parameters`; answers with their values afterwards (a
  // refused one unchanged) and why any was refused.
  virtual ParameterPoll set(const nlohmann::json& parameters, const std::string& client) = 0;
};

}  // namespace jointd::live
