// describe_plugins_json: what `jointd --describe` prints and jointd-tune builds its search spaces
// from. It must be valid JSON carrying each declaration as the plugin states it, let the first
// folder win for a name, and list a plugin that does not load with the reason.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <vector>

#include "describe.hpp"

namespace fs = std::filesystem;
using nlohmann::json;

namespace {

const fs::path kPluginDir = JOINTD_PLUGIN_BUILD_DIR;

json describe(const std::vector<fs::path>& dirs) {
  return json::parse(jointd::loader::describe_plugins_json(dirs));
}

const json* find(const json& list, const std::string& name) {
  for (const auto& item : list) {
    if (item["name"] == name) return &item;
  }
  return nullptr;
}

TEST(DescribeTest, PiDeclarationsComeOutAsDeclared) {
  const json out = describe({kPluginDir});
  const json* pi = find(out["plugins"], "pi");
  ASSERT_NE(pi, nullptr) << out.dump(2);
  EXPECT_EQ((*pi)["rate"], "joint");
  const json* kp = find((*pi)["params"], "kp");
  ASSERT_NE(kp, nullptr);
  EXPECT_EQ((*kp)["type"], "double");
  EXPECT_EQ((*kp)["min"], 0.0);
  EXPECT_EQ((*kp)["max"], 100.0);
  EXPECT_EQ((*kp)["runtime"], true);
  const json* anti_windup = find((*pi)["params"], "anti_windup");
  ASSERT_NE(anti_windup, nullptr);
  EXPECT_EQ((*anti_windup)["type"], "enum");
  EXPECT_EQ((*anti_windup)["choices"], json::array({"back_calculation", "conditional", "none"}));
  EXPECT_FALSE(kp->contains("choices"));
}

TEST(DescribeTest, FirstFolderWinsAndABrokenPluginIsListedWithItsReason) {
  const fs::path dir = fs::temp_directory_path() / "jointd_describe_test";
  fs::create_directories(dir);
  std::ofstream(dir / "jointd_garbage.so") << "not a shared object";
  fs::copy_file(kPluginDir / "jointd_pi.so", dir / "jointd_pi.so",
                fs::copy_options::overwrite_existing);
  const json out = describe({dir, kPluginDir});
  fs::remove_all(dir);

  const json* pi = find(out["plugins"], "pi");
  ASSERT_NE(pi, nullptr);
  EXPECT_EQ((*pi)["path"], (dir / "jointd_pi.so").string());
  ASSERT_EQ(out["refused"].size(), 1u) << out.dump(2);
  EXPECT_EQ(out["refused"][0]["path"], (dir / "jointd_garbage.so").string());
  EXPECT_FALSE(out["refused"][0]["reason"].get<std::string>().empty());
}

TEST(DescribeTest, NoFolderGivesEmptyLists) {
  const json out = describe({fs::path("/nonexistent/jointd")});
  EXPECT_TRUE(out["plugins"].empty());
  EXPECT_TRUE(out["refused"].empty());
}

}  // namespace
