// A YAML configuration made of a file and the files it includes, merged, with every value still
// traceable to the file, line and column it came from — so a mistake anywhere is reported there.
// Values are read with ConfigReader over section(): one reader for the HAL and the daemon.
//
// `include: base.yaml` (or a list) at the top of a file merges the included files first, in order,
// then the file itself on top: maps merge key by key, recursively; a scalar or a sequence replaces
// what it overrides. Include paths are relative to the including file; cycles are refused.
#pragma once

#include <yaml-cpp/yaml.h>
#include <jointd/settings/config_source.hpp>

#include <cstddef>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

namespace jointd::settings {

class Document {
 public:
  // Sections refer into the document, so it stays where it was made.
  static std::unique_ptr<Document> load(const std::filesystem::path& file);
  Document(const Document&) = delete;
  Document& operator=(const Document&) = delete;

  const YAML::Node& root() const noexcept { return root_; }
  // "file:line:column" of the value at `key_path` ("hal.joints[3].board").
  std::string where(std::string_view key_path) const;
  // The folder of the file that set `key_path`: relative paths in values resolve against it.
  std::filesystem::path directory_of(std::string_view key_path) const;
  const std::filesystem::path& main_file() const noexcept { return files_.front(); }

  // A top-level section ("hal", "motion", ...; "" for the whole document) to read with
  // ConfigReader, errors located through this document. Valid while the document lives.
  const ConfigSource& section(std::string_view name) const;

 private:
  struct Origin {
    std::size_t file = 0;
    int line = -1;  // 0-based, -1 unknown
    int column = -1;
  };
  void merge_layer(YAML::Node& into, const YAML::Node& layer, const std::string& path,
                   std::size_t file);
  void load_layer(const std::filesystem::path& file, std::vector<std::filesystem::path>& chain,
                  YAML::Node& into);
  const Origin* origin_of(std::string_view key_path) const;

  Document() = default;
  void index_sections();

  YAML::Node root_;
  std::vector<std::filesystem::path> files_;
  // One node and source per top-level key; sources refer to these nodes.
  std::map<std::string, YAML::Node, std::less<>> section_nodes_;
  std::map<std::string, ConfigSource, std::less<>> sections_;
  std::map<std::string, Origin, std::less<>> origins_;
};

}  // namespace jointd::settings
