// Where a YAML section came from, and the error every reader throws: the vocabulary the HAL's
// configure() and the daemon's config share, with no YAML parsing of its own.
#pragma once

#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>

namespace YAML {
class Node;
}

namespace jointd::settings {

// A YAML mistake a person can act on: "file:line:column: key.path: what was expected".
class ConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Where a config section came from, for error messages. With includes, one section may be
// merged from several files; `locate` then gives the true "file:line:column" of a key path.
struct ConfigSource {
  const YAML::Node& node;  // the section (e.g. "hal")
  std::string file;        // the file of the section itself
  std::function<std::string(std::string_view key_path)> locate = {};

  // "file:line:column" of the value at `key_path` (e.g. "hal.joints[3].board"), which is `at`.
  std::string where(std::string_view key_path, const YAML::Node& at) const;
};

}  // namespace jointd::settings
