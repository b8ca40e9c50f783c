#include <jointd/settings/yaml_file.hpp>

#include <yaml-cpp/eventhandler.h>
#include <jointd/settings/config_source.hpp>

#include <fmt/format.h>

#include <fstream>
#include <iterator>
#include <map>
#include <sstream>
#include <vector>

namespace jointd::settings {

namespace {

// Walks the parser's events keeping, for every open map, the keys seen so far: the second
// occurrence of one is an error at its own mark.
class DuplicateKeyCheck final : public YAML::EventHandler {
 public:
  explicit DuplicateKeyCheck(const std::string& file) : file_(file) {}

  void OnDocumentStart(const YAML::Mark&) override {}
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark& mark, YAML::anchor_t) override { scalar(mark, "~"); }
  void OnAlias(const YAML::Mark& mark, YAML::anchor_t anchor) override {
    scalar(mark, fmt::format("*{}", anchor));  // the same anchor twice is the same key
  }
  void OnScalar(const YAML::Mark& mark, const std::string&, YAML::anchor_t,
                const std::string& value) override {
    scalar(mark, value);
  }
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {
    open(false);
  }
  void OnSequenceEnd() override { close(); }
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {
    open(true);
  }
  void OnMapEnd() override { close(); }

 private:
  struct Collection {
    bool map = false;
    std::string path;
    bool at_key = true;     // a map's next node is a key
    std::string key;        // a map's current key
    std::size_t index = 0;  // a sequence's next element
    std::map<std::string, YAML::Mark, std::less<>> keys;
  };

  // The key path of the node starting now.
  std::string child_path() const {
    if (open_.empty()) return {};
    const Collection& parent = open_.back();
    if (!parent.map) return fmt::format("{}[{}]", parent.path, parent.index);
    if (parent.at_key) return parent.path;  // a complex key: reported at its map
    return parent.path.empty() ? parent.key : parent.path + "." + parent.key;
  }

  void scalar(const YAML::Mark& mark, const std::string& value) {
    if (!open_.empty() && open_.back().map && open_.back().at_key) {
      Collection& map = open_.back();
      const std::string path = map.path.empty() ? value : map.path + "." + value;
      if (const auto first = map.keys.find(value); first != map.keys.end()) {
        throw ConfigError(
            fmt::format("{}:{}:{}: {}: duplicate key '{}' (first at line {}, column "
                        "{})",
                        file_, mark.line + 1, mark.column + 1, path, value, first->second.line + 1,
                        first->second.column + 1));
      }
      map.keys.emplace(value, mark);
      map.key = value;
    }
    done();
  }

  void open(bool map) {
    Collection collection;
    collection.map = map;
    collection.path = child_path();
    open_.push_back(std::move(collection));
  }

  void close() {
    open_.pop_back();
    done();
  }

  // A node ended: its parent moves on to the next key, value or element.
  void done() {
    if (open_.empty()) return;
    Collection& parent = open_.back();
    if (parent.map) {
      parent.at_key = !parent.at_key;
    } else {
      ++parent.index;
    }
  }

  const std::string& file_;
  std::vector<Collection> open_;
};

}  // namespace

YAML::Node parse_yaml(std::string_view text, const std::string& file) {
  try {
    std::istringstream events{std::string(text)};
    YAML::Parser parser(events);
    DuplicateKeyCheck check(file);
    parser.HandleNextDocument(check);
    return YAML::Load(std::string(text));
  } catch (const YAML::Exception& e) {
    throw ConfigError(fmt::format("{}:{}:{}: YAML syntax error: {}", file, e.mark.line + 1,
                                  e.mark.column + 1, e.msg));
  }
}

YAML::Node load_yaml_file(const std::filesystem::path& file, std::string_view context) {
  std::ifstream in(file, std::ios::binary);
  const std::string text{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (!in.is_open() || in.bad()) {
    throw ConfigError(fmt::format("{}: cannot read the file{}", file.string(), context));
  }
  return parse_yaml(text, file.string());
}

}  // namespace jointd::settings
