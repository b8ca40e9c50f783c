// Config files with includes: merged values, and errors that name the file, line, column and key.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include <jointd/settings/config_reader.hpp>

#include <jointd/settings/document.hpp>

namespace jointd::settings {
namespace {

class ConfigDocument : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = std::filesystem::temp_directory_path() /
           ("jointd-config-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    std::filesystem::create_directories(dir_ / "sub");
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }
  std::filesystem::path write(const std::string& name, const std::string& text) {
    const auto path = dir_ / name;
    std::ofstream(path) << text;
    return path;
  }
  std::string error_of(const std::function<void()>& f) {
    try {
      f();
    } catch (const ConfigError& e) {
      return e.what();
    }
    return "no error";
  }
  std::filesystem::path dir_;
};

TEST_F(ConfigDocument, IncludedMapsMergeAndOverridesWin) {
  write("sub/base.yaml",
        "motion:\n  kind: crouch\n  period_s: 8\n  rest_deg: {a: 1, b: 2}\nlist: [1, 2, 3]\n");
  const auto main = write("main.yaml",
                          "include: sub/base.yaml\nmotion:\n  period_s: 6\n  rest_deg: {b: 5}\n"
                          "list: [9]\n");
  const auto doc = Document::load(main);
  const ConfigReader motion(doc->section("motion"), "motion");
  EXPECT_EQ(motion["kind"].text(), "crouch");
  EXPECT_DOUBLE_EQ(motion["period_s"].number(0, 100), 6);
  EXPECT_DOUBLE_EQ(motion["rest_deg"]["a"].number(0, 100), 1);
  EXPECT_DOUBLE_EQ(motion["rest_deg"]["b"].number(0, 100), 5);
  const ConfigReader list(doc->section("list"), "list");
  EXPECT_EQ(list.size(), 1u);  // a sequence replaces, it does not merge
}

TEST_F(ConfigDocument, ErrorsNameTheFileLineColumnAndKeyWhereTheValueWasWritten) {
  const auto base = write("sub/base.yaml", "motion:\n  kind: crouch\n  period_s: fast\n");
  const auto main = write("main.yaml", "include: sub/base.yaml\nmotion:\n  settle_s: -4\n");
  const auto doc = Document::load(main);
  const ConfigReader motion(doc->section("motion"), "motion");
  EXPECT_EQ(error_of([&] { motion["period_s"].number(0, 100); }),
            base.string() + ":3:13: motion.period_s: expected a number in [0, 100], found 'fast'");
  EXPECT_EQ(error_of([&] { motion["settle_s"].number(0, 100); }),
            main.string() + ":3:13: motion.settle_s: expected a number in [0, 100], found '-4'");
}

TEST_F(ConfigDocument, UnknownKeysAndWrongTypesAreNamed) {
  const auto main = write("main.yaml", "daemon:\n  rt_priorty: 80\n  cpus: one\n");
  const auto doc = Document::load(main);
  const ConfigReader daemon(doc->section("daemon"), "daemon");
  EXPECT_EQ(error_of([&] {
              daemon.allow_only({"rt_priority", "cpus"});
            }),
            main.string() +
                ":2:15: daemon.rt_priorty: unknown key (did you mean 'rt_priority'?) (expected one "
                "of: rt_priority, cpus)");
  EXPECT_EQ(error_of([&] { daemon["cpus"].text_list(); }),
            main.string() + ":3:9: daemon.cpus: expected a list, found 'one'");
  EXPECT_EQ(error_of([&] {
              daemon["cpus"].choice({"a", "b"});
            }),
            main.string() + ":3:9: daemon.cpus: expected one of a, b, found 'one'");
}

TEST_F(ConfigDocument, SyntaxErrorsMissingFilesAndCyclesAreRefused) {
  const auto bad = write("bad.yaml", "motion: {kind: crouch\n");
  EXPECT_NE(error_of([&] { Document::load(bad); }).find(bad.string() + ":"), std::string::npos);
  EXPECT_NE(error_of([&] { Document::load(bad); }).find("YAML syntax error"), std::string::npos);

  const auto missing = write("missing.yaml", "include: nowhere.yaml\n");
  // At the line and key that named it, the path resolved, and why.
  EXPECT_NE(error_of([&] { Document::load(missing); })
                .find(missing.string() + ":1:10: include: cannot read the included file " +
                      (missing.parent_path() / "nowhere.yaml").string() +
                      ": No such file or directory (ENOENT)"),
            std::string::npos)
      << error_of([&] { Document::load(missing); });

  write("a.yaml", "include: b.yaml\n");
  const auto b = write("b.yaml", "include: a.yaml\n");
  EXPECT_NE(error_of([&] { Document::load(b); }).find("include cycle"), std::string::npos);
}

TEST_F(ConfigDocument, ADuplicateKeyIsRefusedWhereItIsWrittenTheSecondTime) {
  // Flow style, as the issue found it: yaml-cpp alone keeps one of the two silently.
  const auto flow = write("flow.yaml", "daemon: {rt_priority: 80, rt_priority: 0}\n");
  EXPECT_EQ(error_of([&] { Document::load(flow); }),
            flow.string() +
                ":1:27: daemon.rt_priority: duplicate key 'rt_priority' (first at line 1, column "
                "10)");
  // Block style, nested in a list and a map.
  const auto block = write("block.yaml",
                           "hal:\n  joints:\n    - name: knee\n      board: 0\n"
                           "    - name: hip\n      limits: {min: 1,\n        min: 2}\n");
  EXPECT_EQ(error_of([&] { Document::load(block); }),
            block.string() +
                ":7:9: hal.joints[1].limits.min: duplicate key 'min' (first at line 6, column 16)");
  // A top-level section twice.
  const auto sections = write("sections.yaml", "motion:\n  kind: crouch\nmotion:\n  kind: walk\n");
  EXPECT_EQ(error_of([&] { Document::load(sections); }),
            sections.string() + ":3:1: motion: duplicate key 'motion' (first at line 1, column 1)");
  // In an included file: named there, not in the file that includes it.
  const auto base = write("sub/base.yaml",
                          "joints:\n  stacks:\n    knee: [fam, pi]\n"
                          "    hip: [pi]\n    knee: [pi]\n");
  const auto main = write("main.yaml", "include: sub/base.yaml\n");
  EXPECT_EQ(
      error_of([&] { Document::load(main); }),
      base.string() + ":5:5: joints.stacks.knee: duplicate key 'knee' (first at line 3, column 5)");
}

TEST_F(ConfigDocument, TheSameKeyInDifferentMapsOrOverriddenByAnIncludeIsNoDuplicate) {
  write("sub/base.yaml", "daemon: {rt_priority: 80}\n");
  const auto main = write("main.yaml",
                          "include: sub/base.yaml\ndaemon:\n  rt_priority: 70\n"
                          "a: {min: 1, b: {min: 2}}\nlist: [{min: 1}, {min: 2}]\n");
  const auto doc = Document::load(main);
  const ConfigReader daemon(doc->section("daemon"), "daemon");
  EXPECT_EQ(daemon["rt_priority"].integer(0, 99), 70);
}

TEST_F(ConfigDocument, RelativePathsResolveAgainstTheFileThatWroteThem) {
  write("sub/base.yaml", "hal:\n  sim:\n    model: ../robot.urdf\n");
  const auto main = write("main.yaml", "include: sub/base.yaml\n");
  const auto doc = Document::load(main);
  const ConfigReader model = ConfigReader(doc->section("hal"), "hal")["sim"]["model"];
  EXPECT_EQ(model.path_value(), dir_ / "sub" / "../robot.urdf");
}

}  // namespace
}  // namespace jointd::settings
