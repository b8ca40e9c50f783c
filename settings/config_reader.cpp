#include <jointd/settings/config_reader.hpp>
#include <jointd/settings/spelling.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <sstream>

namespace jointd::settings {

namespace {

std::string describe(const YAML::Node& node) {
  if (!node.IsDefined() || node.IsNull()) return "nothing";
  if (node.IsMap()) return "a map";
  if (node.IsSequence()) return "a list";
  return "'" + node.Scalar() + "'";
}

std::string join(std::span<const std::string_view> words) {
  std::string list;
  for (std::string_view word : words) {
    if (!list.empty()) list += ", ";
    list += word;
  }
  return list;
}

std::string format_number(double value) {
  std::ostringstream out;
  out << value;
  return out.str();
}

// "dir/file.yaml:12:5" -> "dir/file.yaml": the location format of ConfigSource::where.
std::filesystem::path file_of(std::string location) {
  for (int field = 0; field < 2; ++field) {
    const auto colon = location.rfind(':');
    if (colon == std::string::npos || colon + 1 == location.size()) break;
    const bool digits = std::all_of(location.begin() + static_cast<std::ptrdiff_t>(colon) + 1,
                                    location.end(), [](char c) { return c >= '0' && c <= '9'; });
    if (!digits) break;
    location.resize(colon);
  }
  return location;
}

}  // namespace

std::string config_error_message(std::string_view where, std::string_view key_path,
                                 std::string_view what) {
  std::string message(where);
  message += ": ";
  message += key_path;
  message += ": ";
  message += what;
  return message;
}

ConfigReader::ConfigReader(const ConfigSource& source, std::string root_path)
    : source_(&source),
      node_(source.node),
      path_(std::move(root_path)),
      anchor_node_(source.node),
      anchor_path_(path_) {}

ConfigReader::ConfigReader(const ConfigSource& source, YAML::Node node, std::string path,
                           const ConfigReader& parent)
    : source_(&source), node_(std::move(node)), path_(std::move(path)) {
  if (node_.IsDefined()) {
    anchor_node_ = node_;
    anchor_path_ = path_;
  } else {
    anchor_node_ = parent.anchor_node_;
    anchor_path_ = parent.anchor_path_;
  }
}

ConfigReader ConfigReader::operator[](std::string_view key) const {
  const YAML::Node& node = node_;  // const access: a missing key must not be inserted
  YAML::Node child = node.IsDefined() && node.IsMap() ? node[std::string(key)]
                                                      : YAML::Node(YAML::NodeType::Undefined);
  return ConfigReader(*source_, child,
                      path_.empty() ? std::string(key) : path_ + "." + std::string(key), *this);
}

ConfigReader ConfigReader::operator[](std::size_t index) const {
  const YAML::Node& node = node_;
  YAML::Node child = node.IsDefined() && node.IsSequence() && index < node.size()
                         ? node[index]
                         : YAML::Node(YAML::NodeType::Undefined);
  return ConfigReader(*source_, child, path_ + "[" + std::to_string(index) + "]", *this);
}

std::string ConfigReader::where() const {
  return source_->where(anchor_path_, anchor_node_);
}

void ConfigReader::fail(std::string_view what) const {
  throw ConfigError(config_error_message(where(), path_, what));
}

void ConfigReader::require_map() const {
  if (!is_map()) fail("expected a map, found " + describe(node_));
}

void ConfigReader::require_sequence() const {
  if (!is_sequence()) fail("expected a list, found " + describe(node_));
}

void ConfigReader::allow_only(std::initializer_list<std::string_view> allowed) const {
  allow_only(std::span<const std::string_view>(allowed.begin(), allowed.size()));
}

void ConfigReader::allow_only(std::span<const std::string_view> allowed) const {
  require_map();
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    (*this)[key].fail("unknown key" + did_you_mean(key, allowed) +
                      " (expected one of: " + join(allowed) + ")");
  }
}

void ConfigReader::require_readable(const std::filesystem::path& file,
                                    std::string_view what) const {
  int error = 0;
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC);
  struct stat status {};
  if (fd < 0) {
    error = errno;
  } else if (::fstat(fd, &status) == 0 && S_ISDIR(status.st_mode)) {
    error = EISDIR;  // opens, but reads as nothing
  }
  if (fd >= 0) ::close(fd);
  if (error == 0) return;
  const char* name = strerrorname_np(error);
  fail("cannot read " + std::string(what) + " " + std::filesystem::absolute(file).string() + ": " +
       std::strerror(error) + " (" + (name != nullptr ? name : std::to_string(error)) + ")");
}

void ConfigReader::refuse_moved(std::string_view key, std::string_view to,
                                std::string_view why) const {
  const ConfigReader old = (*this)[key];
  if (!old.defined()) return;
  old.fail("has moved to `" + std::string(to) + "` (" + std::string(why) + ")");
}

std::vector<std::string> ConfigReader::keys() const {
  require_map();
  std::vector<std::string> result;
  for (auto it = node_.begin(); it != node_.end(); ++it) result.push_back(it->first.Scalar());
  return result;
}

std::string ConfigReader::scalar(std::string_view expected) const {
  if (!node_.IsDefined()) fail("missing (expected " + std::string(expected) + ")");
  if (!node_.IsScalar()) fail("expected " + std::string(expected) + ", found " + describe(node_));
  return node_.Scalar();
}

double ConfigReader::number(double min, double max) const {
  const std::string range = "a number in [" + format_number(min) + ", " + format_number(max) + "]";
  const std::string text = scalar(range);
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE ||
      !std::isfinite(value) || value < min || value > max) {
    fail("expected " + range + ", found '" + text + "'");
  }
  return value;
}

double ConfigReader::number_or(double fallback, double min, double max) const {
  return defined() ? number(min, max) : fallback;
}

long ConfigReader::integer(long min, long max) const {
  const std::string range = "an integer " + std::to_string(min) + ".." + std::to_string(max);
  const std::string text = scalar(range);
  errno = 0;
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE || value < min ||
      value > max) {
    fail("expected " + range + ", found '" + text + "'");
  }
  return value;
}

long ConfigReader::integer_or(long fallback, long min, long max) const {
  return defined() ? integer(min, max) : fallback;
}

bool ConfigReader::boolean_or(bool fallback) const {
  if (!defined()) return fallback;
  const std::string text = scalar("true or false");
  if (text == "true" || text == "yes" || text == "on") return true;
  if (text == "false" || text == "no" || text == "off") return false;
  fail("expected true or false, found '" + text + "'");
}

std::string ConfigReader::text() const {
  return scalar("a text");
}

std::string ConfigReader::text_or(std::string fallback) const {
  return defined() ? text() : std::move(fallback);
}

std::vector<std::string> ConfigReader::text_list() const {
  require_sequence();
  std::vector<std::string> texts;
  for (std::size_t i = 0; i < size(); ++i) texts.push_back((*this)[i].text());
  return texts;
}

std::size_t ConfigReader::choice(std::initializer_list<std::string_view> choices) const {
  return choice(std::span<const std::string_view>(choices.begin(), choices.size()));
}

std::size_t ConfigReader::choice(std::span<const std::string_view> choices) const {
  const std::string value = scalar("one of " + join(choices));
  const auto found = std::find(choices.begin(), choices.end(), value);
  if (found == choices.end()) fail("expected one of " + join(choices) + ", found '" + value + "'");
  return static_cast<std::size_t>(found - choices.begin());
}

std::size_t ConfigReader::choice_or(std::size_t fallback,
                                    std::initializer_list<std::string_view> choices) const {
  return defined() ? choice(choices) : fallback;
}

std::vector<double> ConfigReader::numbers(std::size_t count, double min, double max) const {
  if (!is_sequence() || size() != count) {
    fail("expected a list of " + std::to_string(count) + " numbers, found " + describe(node_));
  }
  std::vector<double> values;
  for (std::size_t i = 0; i < count; ++i) values.push_back((*this)[i].number(min, max));
  return values;
}

std::filesystem::path ConfigReader::path_value() const {
  const std::filesystem::path value = text();
  if (value.is_absolute()) return value;
  return file_of(source_->where(path_, node_)).parent_path() / value;
}

}  // namespace jointd::settings
