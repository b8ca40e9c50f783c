#include <jointd/hal/backend.hpp>

#include <algorithm>
#include <utility>

namespace jointd::hal {

void Registry::add(std::string name, BackendFactory factory) {
  factories_.emplace_back(std::move(name), std::move(factory));
}

std::unique_ptr<Backend> Registry::create(std::string_view name) const {
  const auto found = std::find_if(factories_.begin(), factories_.end(),
                                  [&](const auto& entry) { return entry.first == name; });
  if (found == factories_.end()) {
    std::string known;
    for (const auto& [known_name, factory] : factories_) {
      known += known.empty() ? known_name : ", " + known_name;
    }
    throw settings::ConfigError("unknown HAL backend '" + std::string(name) + "' (known: " + known +
                                ")");
  }
  return found->second();
}

std::vector<std::string> Registry::names() const {
  std::vector<std::string> result;
  for (const auto& entry : factories_) result.push_back(entry.first);
  return result;
}

}  // namespace jointd::hal
