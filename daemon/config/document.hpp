// A YAML configuration made of a file and the files it includes, merged, with every value still
// traceable to the file, line and column it came from — so a mistake anywhere is reported there.
//
// `include: base.yaml` (or a list) at the top of a file merges the included files first, in order,
// then the file itself on top: maps merge key by key, recursively; a scalar or a sequence replaces
// what it overrides. Include paths are relative to the including file; cycles are refused.
#pragma once

#include <jointd/hal/backend.hpp>
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace jointd::config {

using ConfigError = hal::ConfigError;

class Document {
 public:
  static Document load(const std::filesystem::path& file);

  const YAML::Node& root() const noexcept { return root_; }
  // "file:line:column" of the value at `key_path` ("hal.joints[3].board").
  std::string where(std::string_view key_path) const;
  // The folder of the file that set `key_path`: relative paths in values resolve against it.
  std::filesystem::path directory_of(std::string_view key_path) const;
  const std::filesystem::path& main_file() const noexcept { return files_.front(); }

  // The HAL's view of its section, with errors located through this document; valid while the
  // document lives.
  hal::ConfigSource hal_source() const;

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

  YAML::Node root_;
  YAML::Node hal_;  // the section hal_source() refers to, alive as long as the document
  std::vector<std::filesystem::path> files_;
  std::map<std::string, Origin, std::less<>> origins_;
};

// A place in a Document, for reading values with validation. Every failure throws ConfigError
// "file:line:column: key.path: what was expected, what was found".
class Cursor {
 public:
  Cursor(const Document& document, YAML::Node node, std::string path)
      : document_(&document), node_(std::move(node)), path_(std::move(path)) {}

  Cursor operator[](std::string_view key) const;
  Cursor operator[](std::size_t index) const;
  bool defined() const { return node_.IsDefined() && !node_.IsNull(); }
  bool is_map() const { return node_.IsMap(); }
  bool is_sequence() const { return node_.IsSequence(); }
  std::size_t size() const { return node_.size(); }
  const std::string& path() const noexcept { return path_; }
  const YAML::Node& node() const noexcept { return node_; }
  std::string where() const { return document_->where(path_); }

  [[noreturn]] void fail(std::string_view what) const;
  // Refuses a key outside `allowed`, naming the ones that are.
  void allow_only(std::initializer_list<std::string_view> allowed) const;
  void require_map() const;
  std::vector<std::string> keys() const;  // of a map, in file order

  double number(double min, double max) const;
  double number_or(double fallback, double min, double max) const;
  long integer(long min, long max) const;
  long integer_or(long fallback, long min, long max) const;
  bool boolean_or(bool fallback) const;
  std::string text() const;
  std::string text_or(std::string fallback) const;
  std::string choice(std::initializer_list<std::string_view> choices) const;
  std::vector<std::string> text_list() const;
  std::filesystem::path path_value() const;  // resolved against the folder of its file

 private:
  std::string scalar(std::string_view expected) const;

  const Document* document_;
  YAML::Node node_;
  std::string path_;
};

}  // namespace jointd::config
