// Reading a YAML section (a backend's, the daemon's) with validation. Every mistake throws
// ConfigError "file:line:column: key.path: what was expected, what was found", located through
// ConfigSource::where (so values merged from included files point at the file that set them).
// A missing key is reported at its parent, the closest place that exists in a file.
#pragma once

#include <yaml-cpp/yaml.h>
#include <jointd/settings/config_source.hpp>

#include <cstddef>
#include <filesystem>
#include <initializer_list>
#include <span>
#include <string>
#include <string_view>
#include <vector>

namespace jointd::settings {

// The one message format for YAML mistakes: "<where>: <key path>: <what>".
std::string config_error_message(std::string_view where, std::string_view key_path,
                                 std::string_view what);

class ConfigReader {
 public:
  // The section root, named `root_path` in messages ("hal"; "" for a whole document).
  explicit ConfigReader(const ConfigSource& source, std::string root_path = "hal");

  ConfigReader operator[](std::string_view key) const;
  ConfigReader operator[](std::size_t index) const;

  bool defined() const { return node_.IsDefined() && !node_.IsNull(); }
  // A missing key's node is not a map, a list or a size (yaml-cpp would throw on it).
  bool is_map() const { return node_.IsDefined() && node_.IsMap(); }
  bool is_sequence() const { return node_.IsDefined() && node_.IsSequence(); }
  std::size_t size() const { return node_.IsDefined() ? node_.size() : 0; }
  const std::string& path() const noexcept { return path_; }
  const YAML::Node& node() const noexcept { return node_; }
  std::string where() const;

  [[noreturn]] void fail(std::string_view what) const;
  void require_map() const;
  void require_sequence() const;
  // Refuses a key outside `allowed`, naming the ones that are (catches typos).
  void allow_only(std::initializer_list<std::string_view> allowed) const;
  void allow_only(std::span<const std::string_view> allowed) const;
  std::vector<std::string> keys() const;  // of a map, in file order

  double number(double min, double max) const;
  double number_or(double fallback, double min, double max) const;
  long integer(long min, long max) const;
  long integer_or(long fallback, long min, long max) const;
  bool boolean_or(bool fallback) const;
  std::string text() const;
  std::string text_or(std::string fallback) const;
  std::vector<std::string> text_list() const;  // a list of texts
  // Index into `choices` of the value.
  std::size_t choice(std::initializer_list<std::string_view> choices) const;
  std::size_t choice(std::span<const std::string_view> choices) const;
  std::size_t choice_or(std::size_t fallback,
                        std::initializer_list<std::string_view> choices) const;
  // A list of exactly `count` numbers, each in [min, max].
  std::vector<double> numbers(std::size_t count, double min, double max) const;
  // A file name, resolved against the folder of the file that set it.
  std::filesystem::path path_value() const;
  // Fails at this key unless `file` (what it named, resolved) can be read: "cannot read `what`
  // /the/absolute/path: No such file or directory (ENOENT)".
  void require_readable(const std::filesystem::path& file, std::string_view what) const;
  // Refuses `key` of this section, set in an older config, at its file:line: "moved to `to`".
  void refuse_moved(std::string_view key, std::string_view to, std::string_view why) const;

 private:
  ConfigReader(const ConfigSource& source, YAML::Node node, std::string path,
               const ConfigReader& parent);
  std::string scalar(std::string_view expected) const;

  const ConfigSource* source_;
  YAML::Node node_;
  std::string path_;
  // Where to point when this node is missing: the nearest ancestor present in a file.
  YAML::Node anchor_node_;
  std::string anchor_path_;
};

}  // namespace jointd::settings
