#include <jointd/settings/document.hpp>

#include <jointd/settings/config_reader.hpp>
#include <jointd/settings/yaml_file.hpp>

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

namespace jointd::settings {

namespace {

std::string join(std::string_view path, std::string_view key) {
  if (path.empty()) return std::string(key);
  std::string result(path);
  result += '.';
  result += key;
  return result;
}

std::string indexed(std::string_view path, std::size_t index) {
  std::string result(path);
  result += '[';
  result += std::to_string(index);
  result += ']';
  return result;
}

// "hal.joints[3].board" -> "hal.joints[3]" -> "hal.joints" -> "hal" -> "".
std::string_view parent_path(std::string_view path) {
  const auto cut = path.find_last_of(".[");
  return cut == std::string_view::npos ? std::string_view{} : path.substr(0, cut);
}

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  return "'" + node.Scalar() + "'";
}

}  // namespace

std::unique_ptr<Document> Document::load(const std::filesystem::path& file) {
  std::unique_ptr<Document> document(new Document);
  std::vector<std::filesystem::path> chain;
  document->root_ = YAML::Node(YAML::NodeType::Map);
  document->load_layer(file, chain, document->root_);
  document->index_sections();
  return document;
}

void Document::load_layer(const std::filesystem::path& file,
                          std::vector<std::filesystem::path>& chain, YAML::Node& into) {
  std::error_code ec;
  const std::filesystem::path canonical = std::filesystem::weakly_canonical(file, ec);
  if (std::find(chain.begin(), chain.end(), canonical) != chain.end()) {
    throw ConfigError(chain.back().string() + ": include cycle: " + file.string() +
                      " includes itself");
  }
  YAML::Node layer =
      load_yaml_file(file, chain.empty() ? "" : " (included from " + chain.back().string() + ")");
  const std::size_t index = files_.size();
  files_.push_back(file);
  if (layer.IsNull()) return;  // an empty file adds nothing
  if (!layer.IsMap()) {
    throw ConfigError(file.string() + ": the top level must be a map of sections, found " +
                      describe(layer));
  }
  if (const YAML::Node includes = layer["include"]) {
    const ConfigSource source{includes, file.string()};
    const ConfigReader include(source, "include");
    const std::vector<std::string> names =
        includes.IsSequence() ? include.text_list() : std::vector<std::string>{include.text()};
    chain.push_back(canonical);
    for (std::size_t i = 0; i < names.size(); ++i) {
      const std::filesystem::path included = file.parent_path() / names[i];
      (includes.IsSequence() ? include[i] : include)
          .require_readable(included, "the included file");
      load_layer(included, chain, into);
    }
    chain.pop_back();
    layer.remove("include");
  }
  merge_layer(into, layer, "", index);
}

void Document::merge_layer(YAML::Node& into, const YAML::Node& layer, const std::string& path,
                           std::size_t file) {
  for (auto it = layer.begin(); it != layer.end(); ++it) {
    const std::string key = it->first.Scalar();
    const std::string child_path = join(path, key);
    const YAML::Node value = it->second;
    const YAML::Mark mark = value.Mark().is_null() ? it->first.Mark() : value.Mark();
    origins_[child_path] = Origin{file, mark.line, mark.column};
    YAML::Node existing = into[key];
    if (existing.IsMap() && value.IsMap()) {
      merge_layer(existing, value, child_path, file);
      continue;
    }
    existing = value;  // rebinds the slot in `into` (yaml-cpp nodes are references)
    // Record where everything under a replaced value came from.
    auto record = [&](auto&& self, const YAML::Node& node, const std::string& at) -> void {
      if (node.IsMap()) {
        for (auto child = node.begin(); child != node.end(); ++child) {
          const std::string p = join(at, child->first.Scalar());
          const YAML::Mark m =
              child->second.Mark().is_null() ? child->first.Mark() : child->second.Mark();
          origins_[p] = Origin{file, m.line, m.column};
          self(self, child->second, p);
        }
      } else if (node.IsSequence()) {
        for (std::size_t i = 0; i < node.size(); ++i) {
          const std::string p = indexed(at, i);
          origins_[p] = Origin{file, node[i].Mark().line, node[i].Mark().column};
          self(self, node[i], p);
        }
      }
    };
    record(record, value, child_path);
  }
}

const Document::Origin* Document::origin_of(std::string_view key_path) const {
  for (std::string_view p = key_path;; p = parent_path(p)) {
    if (const auto found = origins_.find(p); found != origins_.end()) return &found->second;
    if (p.empty()) return nullptr;
  }
}

std::string Document::where(std::string_view key_path) const {
  const Origin* origin = origin_of(key_path);
  if (origin == nullptr) return main_file().string();
  std::string result = files_[origin->file].string();
  if (origin->line >= 0) {
    result += fmt::format(":{}:{}", origin->line + 1, origin->column + 1);
  }
  return result;
}

std::filesystem::path Document::directory_of(std::string_view key_path) const {
  const Origin* origin = origin_of(key_path);
  return files_[origin == nullptr ? 0 : origin->file].parent_path();
}

void Document::index_sections() {
  const YAML::Node& root = root_;
  section_nodes_.emplace("", root_);
  for (auto it = root.begin(); it != root.end(); ++it) {
    section_nodes_.emplace(it->first.Scalar(), it->second);
  }
  const Document* self = this;
  auto locate = [self](std::string_view key_path) { return self->where(key_path); };
  for (const auto& [name, node] : section_nodes_) {
    sections_.emplace(name, ConfigSource{node, where(name), locate});
  }
}

const ConfigSource& Document::section(std::string_view name) const {
  static const YAML::Node missing(YAML::NodeType::Undefined);
  if (const auto found = sections_.find(name); found != sections_.end()) return found->second;
  static const ConfigSource none{missing, ""};
  return none;
}

}  // namespace jointd::settings
