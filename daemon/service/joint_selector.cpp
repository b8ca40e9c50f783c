#include "service/joint_selector.hpp"

#include <fmt/format.h>
#include <jointd/settings/spelling.hpp>

#include <algorithm>

namespace jointd::service {

using control::Json;
using control::kInvalidParams;
using control::RpcError;

namespace {

std::vector<std::string> names_in(const Json* selector) {
  if (selector == nullptr) throw RpcError(kInvalidParams, "missing parameter \"joints\"");
  std::vector<std::string> names;
  if (selector->is_string()) {
    names.push_back(selector->get<std::string>());
  } else if (selector->is_array() && !selector->empty()) {
    for (const Json& name : *selector) {
      if (!name.is_string()) {
        throw RpcError(kInvalidParams, "\"joints\" must list joint or group names (strings)");
      }
      names.push_back(name.get<std::string>());
    }
  } else {
    throw RpcError(kInvalidParams,
                   "\"joints\" must be a joint name, a group name, \"all\" or a list of names");
  }
  return names;
}

}  // namespace

std::string joined(const std::vector<std::string>& names) {
  std::string text;
  for (const std::string& name : names) text += (text.empty() ? "" : ", ") + name;
  return text;
}

JointSelector::JointSelector(std::vector<std::string> joints, JointGroups groups)
    : joints_(std::move(joints)), groups_(std::move(groups)) {}

Selection JointSelector::select(const Json* selector) const {
  const std::vector<std::string> names = names_in(selector);
  Selection selection;
  selection.text = joined(names);
  for (const std::string& name : names) {
    const Resolved resolved = resolve(name);
    for (std::size_t j : resolved.joints) {
      if (std::find(selection.joints.begin(), selection.joints.end(), j) ==
          selection.joints.end()) {
        selection.joints.push_back(j);
      }
    }
    if (resolved.is_joint) selection.one_joint = names.size() == 1;
  }
  return selection;
}

JointSelector::Resolved JointSelector::resolve(const std::string& name) const {
  Resolved found;
  if (name == "all" || name == "*") {
    for (std::size_t j = 0; j < joints_.size(); ++j) found.joints.push_back(j);
    return found;
  }
  if (const auto group = groups_.find(name); group != groups_.end()) {
    found.joints = group->second;
    return found;
  }
  const auto joint = std::find(joints_.begin(), joints_.end(), name);
  if (joint == joints_.end()) {
    std::vector<std::string> group_names;
    for (const auto& [group_name, members] : groups_) group_names.push_back(group_name);
    std::vector<std::string> every_name(joints_.begin(), joints_.end());
    every_name.insert(every_name.end(), group_names.begin(), group_names.end());
    throw RpcError(kInvalidParams,
                   fmt::format("no joint or group \"{}\"{} (joints: {}; groups: {})", name,
                               settings::did_you_mean(name, every_name), joined(joints_),
                               group_names.empty() ? "none" : joined(group_names)));
  }
  found.is_joint = true;
  found.joints.push_back(static_cast<std::size_t>(joint - joints_.begin()));
  return found;
}

}  // namespace jointd::service
