// Reading a YAML file the way every config of jointd is read: as yaml-cpp does, except that a map
// with the same key twice is refused (yaml-cpp keeps one of them silently, so
// `daemon: {rt_priority: 80, rt_priority: 0}` would run at a priority nobody meant).
#pragma once

#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <string>
#include <string_view>

namespace jointd::settings {

// The first document of `text`, which came from `file` (for messages). Throws ConfigError
// "file:line:column: YAML syntax error: ..." or "file:line:column: key.path: duplicate key 'k'
// (first at line L, column C)".
YAML::Node parse_yaml(std::string_view text, const std::string& file);

// parse_yaml() of the file's contents; a file that cannot be read is a ConfigError
// "file: cannot read the file" followed by `context` (e.g. " (included from main.yaml)").
YAML::Node load_yaml_file(const std::filesystem::path& file, std::string_view context = {});

}  // namespace jointd::settings
