// The `joints` field of a request: a joint name, a group of `joints.groups`, "all" (or "*"), or a
// list of those, turned into joint indices (each once, in the order named). Pure: it knows the
// joints by name, not the loop.
#pragma once

#include <cstddef>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "control/json_rpc.hpp"

namespace jointd::service {

using JointGroups = std::map<std::string, std::vector<std::size_t>, std::less<>>;

struct Selection {
  std::vector<std::size_t> joints;
  bool one_joint = false;  // named a single joint, not a group or all
  std::string text;        // as given, for messages
};

class JointSelector {
 public:
  // `joints`: the names in loop order; `groups`: members as indices into them.
  JointSelector(std::vector<std::string> joints, JointGroups groups);

  // Throws RpcError kInvalidParams for a missing or malformed selector or an unknown name (the
  // message lists the joints and groups there are).
  Selection select(const control::Json* selector) const;

  const std::vector<std::string>& joints() const noexcept { return joints_; }
  const JointGroups& groups() const noexcept { return groups_; }

 private:
  struct Resolved {
    std::vector<std::size_t> joints;
    bool is_joint = false;  // a joint's name, not a group or all
  };
  Resolved resolve(const std::string& name) const;

  std::vector<std::string> joints_;
  JointGroups groups_;
};

// "a, b, c", for messages.
std::string joined(const std::vector<std::string>& names);

}  // namespace jointd::service
