// Loads controller plugins (shared objects behind controller_abi.h) and refuses a bad one with a
// message a person can act on: the path, dlerror's text, the missing symbol, the ABI version found
// against the one expected, or the descriptor field that is wrong. Never on the real-time path.
#pragma once

#include <jointd/controller_abi.h>

#include <filesystem>
#include <memory>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>

namespace jointd::loader {

class PluginLoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// A loaded, validated plugin. Copies share the library, which stays mapped until the last copy is
// gone: keep one alive for as long as the descriptor, or any instance made through it, is in use.
class ControllerPlugin {
 public:
  const jointd_controller_descriptor& descriptor() const noexcept { return *descriptor_; }
  const std::filesystem::path& path() const noexcept { return path_; }

 private:
  friend ControllerPlugin load_controller_plugin(const std::filesystem::path& path);
  ControllerPlugin(std::filesystem::path path, std::shared_ptr<void> library,
                   const jointd_controller_descriptor* descriptor)
      : path_(std::move(path)), library_(std::move(library)), descriptor_(descriptor) {}

  std::filesystem::path path_;
  std::shared_ptr<void> library_;  // the dlopen handle; dlclose runs with the last copy
  const jointd_controller_descriptor* descriptor_;
};

// dlopens `path` (RTLD_NOW | RTLD_LOCAL), resolves JOINTD_CONTROLLER_ENTRY_SYMBOL, checks the ABI
// version and the descriptor. Throws PluginLoadError.
ControllerPlugin load_controller_plugin(const std::filesystem::path& path);

// `<dir>/jointd_<name>.so` from the first of `search_dirs` that holds it. Throws PluginLoadError
// naming every folder searched.
std::filesystem::path find_controller_plugin(std::string_view name,
                                             std::span<const std::filesystem::path> search_dirs);

// find_controller_plugin, then load_controller_plugin, then a check that the plugin calls
// itself `name`.
ControllerPlugin load_controller_plugin_by_name(std::string_view name,
                                                std::span<const std::filesystem::path> search_dirs);

// "" when the descriptor is usable, else which field is wrong and why. The ABI version is not
// checked here: a descriptor of another version may not even share this layout past that field.
std::string descriptor_problem(const jointd_controller_descriptor& descriptor);

}  // namespace jointd::loader
