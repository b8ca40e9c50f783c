#include "plugin_loader.hpp"

#include <dlfcn.h>
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <initializer_list>
#include <string>
#include <system_error>
#include <type_traits>

namespace jointd::loader {
namespace {

// Plugin and parameter names appear in file names, YAML keys and "pi.kp"-style paths.
bool is_identifier(std::string_view text) {
  return !text.empty() && std::all_of(text.begin(), text.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_';
  });
}

std::string quoted_or_null(const char* text) {
  return text == nullptr ? std::string("null") : fmt::format("\"{}\"", text);
}

// An enum's choices, counted up to the terminating NULL; stops past any plausible count so a
// missing terminator is reported instead of read past.
constexpr std::size_t kMaxChoices = 1024;
std::size_t count_choices(const char* const* choices) {
  std::size_t count = 0;
  while (count <= kMaxChoices && choices[count] != nullptr) ++count;
  return count;
}

bool is_whole(double value) {
  return value == std::trunc(value);
}

// A plugin may leave any bits in an enum field; loading them as the enum type would be undefined
// behaviour when they name no enumerator, so they are read as the underlying integer.
template <class Enum>
std::underlying_type_t<Enum> raw_value(const Enum& field) {
  std::underlying_type_t<Enum> raw;
  std::memcpy(&raw, &field, sizeof raw);
  return raw;
}

// An enum's choices: NULL-terminated identifiers, one for each value of its range.
std::string choices_problem(const jointd_param_decl& p) {
  if (p.choices == nullptr) return "choices is null for an enum";
  const std::size_t count = count_choices(p.choices);
  if (count > kMaxChoices) {
    return fmt::format("choices has no NULL terminator within {} entries", kMaxChoices);
  }
  if (count == 0) return "choices is empty for an enum";
  for (std::size_t i = 0; i < count; ++i) {
    if (!is_identifier(p.choices[i])) {
      return fmt::format("choices[{}] \"{}\" must be lower-case letters, digits and '_'", i,
                         p.choices[i]);
    }
  }
  if (p.min_value != 0.0 || p.max_value != static_cast<double>(count - 1)) {
    return fmt::format("range [{}, {}] does not match the {} choices (expected [0, {}])",
                       p.min_value, p.max_value, count, count - 1);
  }
  return {};
}

std::string param_problem(const jointd_param_decl& p) {
  if (p.name == nullptr || !is_identifier(p.name)) {
    return fmt::format("name {} must be lower-case letters, digits and '_'",
                       quoted_or_null(p.name));
  }
  if (const auto type = raw_value(p.type); type > JOINTD_PARAM_ENUM) {
    return fmt::format("type {} is not a jointd_param_type (0 double, 1 int, 2 bool, 3 enum)",
                       type);
  }
  if (p.unit == nullptr) return "unit is null (use \"\" when dimensionless)";
  if (p.doc == nullptr || *p.doc == '\0') return "doc is empty";
  if (!std::isfinite(p.min_value) || !std::isfinite(p.max_value) ||
      !std::isfinite(p.default_value)) {
    return fmt::format("min_value {}, max_value {} and default_value {} must all be finite",
                       p.min_value, p.max_value, p.default_value);
  }
  if (p.min_value > p.max_value) {
    return fmt::format("min_value {} is above max_value {}", p.min_value, p.max_value);
  }
  if (p.default_value < p.min_value || p.default_value > p.max_value) {
    return fmt::format("default_value {} is outside [min_value, max_value] = [{}, {}]",
                       p.default_value, p.min_value, p.max_value);
  }
  if (p.type != JOINTD_PARAM_DOUBLE &&
      !(is_whole(p.min_value) && is_whole(p.max_value) && is_whole(p.default_value))) {
    return fmt::format("min_value {}, max_value {} and default_value {} must be whole numbers",
                       p.min_value, p.max_value, p.default_value);
  }
  if (p.type == JOINTD_PARAM_BOOL && (p.min_value != 0.0 || p.max_value != 1.0)) {
    return fmt::format("a bool's range must be [0, 1], not [{}, {}]", p.min_value, p.max_value);
  }
  if (p.type == JOINTD_PARAM_ENUM) {
    if (std::string problem = choices_problem(p); !problem.empty()) return problem;
  } else if (p.choices != nullptr) {
    return "choices is set, but only an enum has choices";
  }
  if ((p.flags & ~(JOINTD_PARAM_RUNTIME | JOINTD_PARAM_LIMIT | JOINTD_PARAM_AUTO)) != 0u) {
    return fmt::format(
        "flags 0x{:x} has bits other than JOINTD_PARAM_RUNTIME, JOINTD_PARAM_LIMIT and "
        "JOINTD_PARAM_AUTO",
        p.flags);
  }
  if ((p.flags & JOINTD_PARAM_AUTO) != 0u && p.type != JOINTD_PARAM_INT &&
      p.type != JOINTD_PARAM_DOUBLE) {
    return "JOINTD_PARAM_AUTO on a parameter that is not a number";
  }
  return {};
}

struct RequiredField {
  const char* name;
  bool present;
};

const char* first_missing(std::initializer_list<RequiredField> fields) {
  for (const RequiredField& field : fields) {
    if (!field.present) return field.name;
  }
  return nullptr;
}

}  // namespace

std::string descriptor_problem(const jointd_controller_descriptor& d) {
  if (d.name == nullptr || !is_identifier(d.name)) {
    return fmt::format("name {} must be lower-case letters, digits and '_'",
                       quoted_or_null(d.name));
  }
  if (d.summary == nullptr) return "summary is null";
  if (const auto rate = raw_value(d.rate); rate > JOINTD_RATE_JOINT) {
    return fmt::format("rate {} is neither JOINTD_RATE_TRAJECTORY (0) nor JOINTD_RATE_JOINT (1)",
                       rate);
  }
  if (d.param_count > JOINTD_MAX_PARAMS) {
    return fmt::format("param_count {} exceeds JOINTD_MAX_PARAMS ({})", d.param_count,
                       JOINTD_MAX_PARAMS);
  }
  if (d.param_count > 0 && d.params == nullptr) {
    return fmt::format("params is null but param_count is {}", d.param_count);
  }
  if (const char* missing = first_missing({
          {"create", d.create != nullptr},
          {"destroy", d.destroy != nullptr},
          {"configure", d.configure != nullptr},
          {"activate", d.activate != nullptr},
          {"deactivate", d.deactivate != nullptr},
          {"set_params", d.set_params != nullptr},
          {"update", d.update != nullptr},
      })) {
    return fmt::format("{} is null", missing);
  }
  if (const jointd_learner_ops* ops = d.learner; ops != nullptr) {
    if (const char* missing = first_missing({
            {"state_size", ops->state_size != nullptr},
            {"export_state", ops->export_state != nullptr},
            {"import_state", ops->import_state != nullptr},
            {"reset", ops->reset != nullptr},
            {"checkpoint", ops->checkpoint != nullptr},
            {"rollback", ops->rollback != nullptr},
        })) {
      return fmt::format("learner->{} is null", missing);
    }
  }
  for (std::size_t i = 0; i < d.param_count; ++i) {
    const jointd_param_decl& p = d.params[i];
    if (std::string problem = param_problem(p); !problem.empty()) {
      return fmt::format("params[{}] ({}): {}", i, quoted_or_null(p.name), problem);
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (std::strcmp(d.params[j].name, p.name) == 0) {
        return fmt::format("params[{}] and params[{}] are both named \"{}\"", j, i, p.name);
      }
    }
  }
  return {};
}

ControllerPlugin load_controller_plugin(const std::filesystem::path& path) {
  // Without a slash dlopen would search LD_LIBRARY_PATH and the system folders instead.
  const std::string file = path.has_parent_path() ? path.string() : "./" + path.string();
  void* handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (handle == nullptr) {
    throw PluginLoadError(
        fmt::format("cannot load controller plugin {}: {}", path.string(), dlerror()));
  }
  std::shared_ptr<void> library(handle, [](void* h) { dlclose(h); });

  dlerror();  // a null symbol is told apart from a missing one by dlerror alone
  void* symbol = dlsym(handle, JOINTD_CONTROLLER_ENTRY_SYMBOL);
  if (const char* error = dlerror(); error != nullptr || symbol == nullptr) {
    throw PluginLoadError(fmt::format("controller plugin {} does not export {}: {}", path.string(),
                                      JOINTD_CONTROLLER_ENTRY_SYMBOL,
                                      error != nullptr ? error : "the symbol is null"));
  }
  const auto entry = reinterpret_cast<jointd_controller_entry_fn>(symbol);
  const jointd_controller_descriptor* descriptor = entry();
  if (descriptor == nullptr) {
    throw PluginLoadError(fmt::format("controller plugin {}: {}() returned no descriptor",
                                      path.string(), JOINTD_CONTROLLER_ENTRY_SYMBOL));
  }
  if (descriptor->abi_version != JOINTD_CONTROLLER_ABI_VERSION) {
    throw PluginLoadError(fmt::format(
        "controller plugin {}: ABI version found {}, expected {}; rebuild it against this "
        "jointd's controller_abi.h",
        path.string(), descriptor->abi_version, JOINTD_CONTROLLER_ABI_VERSION));
  }
  if (std::string problem = descriptor_problem(*descriptor); !problem.empty()) {
    throw PluginLoadError(
        fmt::format("controller plugin {}: invalid descriptor: {}", path.string(), problem));
  }
  return ControllerPlugin(path, std::move(library), descriptor);
}

std::filesystem::path find_controller_plugin(std::string_view name,
                                             std::span<const std::filesystem::path> search_dirs) {
  if (!is_identifier(name)) {
    throw PluginLoadError(fmt::format(
        "\"{}\" is not a controller name: use lower-case letters, digits and '_'", name));
  }
  const std::string file = fmt::format("jointd_{}.so", name);
  std::string searched;
  for (const std::filesystem::path& dir : search_dirs) {
    const std::filesystem::path candidate = dir / file;
    std::error_code ignored;  // an unreadable folder is just one that does not hold the plugin
    if (std::filesystem::is_regular_file(candidate, ignored)) return candidate;
    searched += searched.empty() ? dir.string() : ", " + dir.string();
  }
  if (searched.empty()) {
    throw PluginLoadError(
        fmt::format("no controller plugin \"{}\": no folders to look for {} in", name, file));
  }
  throw PluginLoadError(
      fmt::format("no controller plugin \"{}\": {} is in none of {}", name, file, searched));
}

ControllerPlugin load_controller_plugin_by_name(
    std::string_view name, std::span<const std::filesystem::path> search_dirs) {
  ControllerPlugin plugin = load_controller_plugin(find_controller_plugin(name, search_dirs));
  if (plugin.descriptor().name != name) {
    throw PluginLoadError(fmt::format("controller plugin {} calls itself \"{}\", expected \"{}\"",
                                      plugin.path().string(), plugin.descriptor().name, name));
  }
  return plugin;
}

}  // namespace jointd::loader
