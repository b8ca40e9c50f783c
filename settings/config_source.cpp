#include <yaml-cpp/yaml.h>
#include <jointd/settings/config_source.hpp>

namespace jointd::settings {

std::string ConfigSource::where(std::string_view key_path, const YAML::Node& at) const {
  if (locate) return locate(key_path);
  const YAML::Mark mark = at.Mark();
  if (mark.is_null()) return file;
  return file + ":" + std::to_string(mark.line + 1) + ":" + std::to_string(mark.column + 1);
}

}  // namespace jointd::settings
