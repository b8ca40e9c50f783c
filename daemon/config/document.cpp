#include "document.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <limits>

namespace jointd::config {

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

Document Document::load(const std::filesystem::path& file) {
  Document document;
  std::vector<std::filesystem::path> chain;
  document.root_ = YAML::Node(YAML::NodeType::Map);
  document.load_layer(file, chain, document.root_);
  const YAML::Node& root = document.root_;
  if (const YAML::Node hal = root["hal"]; hal.IsDefined()) document.hal_ = hal;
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
  YAML::Node layer;
  try {
    layer = YAML::LoadFile(file.string());
  } catch (const YAML::BadFile&) {
    throw ConfigError(file.string() + ": cannot read the file" +
                      (chain.empty() ? "" : " (included from " + chain.back().string() + ")"));
  } catch (const YAML::Exception& e) {
    throw ConfigError(file.string() + ":" + std::to_string(e.mark.line + 1) + ":" +
                      std::to_string(e.mark.column + 1) + ": YAML syntax error: " + e.msg);
  }
  const std::size_t index = files_.size();
  files_.push_back(file);
  if (layer.IsNull()) return;  // an empty file adds nothing
  if (!layer.IsMap()) {
    throw ConfigError(file.string() + ": the top level must be a map of sections, found " +
                      describe(layer));
  }
  if (const YAML::Node includes = layer["include"]) {
    Cursor include_cursor(*this, includes, "include");
    origins_["include"] = Origin{index, includes.Mark().line, includes.Mark().column};
    const std::vector<std::string> names =
        includes.IsSequence() ? include_cursor.text_list()
                              : std::vector<std::string>{include_cursor.text()};
    chain.push_back(canonical);
    for (const std::string& name : names) {
      load_layer(file.parent_path() / name, chain, into);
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

hal::ConfigSource Document::hal_source() const {
  const Document* self = this;
  return hal::ConfigSource{hal_, where("hal"),
                           [self](std::string_view key_path) { return self->where(key_path); }};
}

Cursor Cursor::operator[](std::string_view key) const {
  const YAML::Node& node = node_;
  YAML::Node child = node.IsMap() ? node[std::string(key)] : YAML::Node(YAML::NodeType::Undefined);
  return Cursor(*document_, child, join(path_, key));
}

Cursor Cursor::operator[](std::size_t index) const {
  const YAML::Node& node = node_;
  return Cursor(*document_, node[index], indexed(path_, index));
}

void Cursor::fail(std::string_view what) const {
  throw ConfigError(where() + ": " + path_ + ": " + std::string(what));
}

void Cursor::require_map() const {
  if (!node_.IsMap()) fail("expected a map, found " + describe(node_));
}

void Cursor::allow_only(std::initializer_list<std::string_view> allowed) const {
  require_map();
  for (auto it = node_.begin(); it != node_.end(); ++it) {
    const std::string key = it->first.Scalar();
    if (std::find(allowed.begin(), allowed.end(), key) != allowed.end()) continue;
    std::string list;
    for (std::string_view a : allowed) list += (list.empty() ? "" : ", ") + std::string(a);
    (*this)[key].fail("unknown key (expected one of: " + list + ")");
  }
}

std::vector<std::string> Cursor::keys() const {
  require_map();
  std::vector<std::string> result;
  for (auto it = node_.begin(); it != node_.end(); ++it) result.push_back(it->first.Scalar());
  return result;
}

std::string Cursor::scalar(std::string_view expected) const {
  if (!node_.IsScalar()) fail("expected " + std::string(expected) + ", found " + describe(node_));
  return node_.Scalar();
}

double Cursor::number(double min, double max) const {
  const std::string text = scalar("a number");
  errno = 0;
  char* end = nullptr;
  const double value = std::strtod(text.c_str(), &end);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE ||
      !std::isfinite(value)) {
    fail("expected a number, found '" + text + "'");
  }
  if (value < min || value > max) {
    fail(fmt::format("{} is outside [{}, {}]", text, min, max));
  }
  return value;
}

double Cursor::number_or(double fallback, double min, double max) const {
  return defined() ? number(min, max) : fallback;
}

long Cursor::integer(long min, long max) const {
  const std::string text = scalar("an integer");
  errno = 0;
  char* end = nullptr;
  const long value = std::strtol(text.c_str(), &end, 10);
  if (text.empty() || end != text.c_str() + text.size() || errno == ERANGE) {
    fail("expected an integer, found '" + text + "'");
  }
  if (value < min || value > max) {
    fail(fmt::format("{} is outside [{}, {}]", text, min, max));
  }
  return value;
}

long Cursor::integer_or(long fallback, long min, long max) const {
  return defined() ? integer(min, max) : fallback;
}

bool Cursor::boolean_or(bool fallback) const {
  if (!defined()) return fallback;
  const std::string text = scalar("true or false");
  if (text == "true" || text == "yes" || text == "on" || text == "1") return true;
  if (text == "false" || text == "no" || text == "off" || text == "0") return false;
  fail("expected true or false, found '" + text + "'");
}

std::string Cursor::text() const { return scalar("a text"); }

std::string Cursor::text_or(std::string fallback) const {
  return defined() ? text() : std::move(fallback);
}

std::string Cursor::choice(std::initializer_list<std::string_view> choices) const {
  std::string list;
  for (std::string_view c : choices) list += (list.empty() ? "" : ", ") + std::string(c);
  const std::string value = scalar("one of " + list);
  if (std::find(choices.begin(), choices.end(), value) == choices.end()) {
    fail("expected one of " + list + ", found '" + value + "'");
  }
  return value;
}

std::vector<std::string> Cursor::text_list() const {
  if (!node_.IsSequence()) fail("expected a list, found " + describe(node_));
  std::vector<std::string> result;
  for (std::size_t i = 0; i < node_.size(); ++i) result.push_back((*this)[i].text());
  return result;
}

std::filesystem::path Cursor::path_value() const {
  const std::filesystem::path value = text();
  return value.is_absolute() ? value : document_->directory_of(path_) / value;
}

}  // namespace jointd::config
