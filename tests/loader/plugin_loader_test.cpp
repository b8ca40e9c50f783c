#include "plugin_loader.hpp"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <dlfcn.h>

#include <array>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "params.hpp"
#include "sample_descriptor.hpp"

namespace jointd::loader {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const fs::path kPluginDir = JOINTD_PLUGIN_BUILD_DIR;
const fs::path kTestPluginDir = JOINTD_TEST_PLUGIN_DIR;

// The message of the PluginLoadError that `load` throws; fails the test if it throws none.
std::string refusal(const std::function<void()>& load) {
  try {
    load();
  } catch (const PluginLoadError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no PluginLoadError";
  return {};
}

// A fresh folder under the test's temporary directory, removed afterwards.
class TempDir {
 public:
  TempDir() : path_(fs::temp_directory_path() / ("jointd_loader_test_" + unique_suffix())) {
    fs::create_directories(path_);
  }
  ~TempDir() { fs::remove_all(path_); }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;
  const fs::path& path() const { return path_; }

 private:
  static std::string unique_suffix() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    return std::string(info->test_suite_name()) + "_" + info->name();
  }
  fs::path path_;
};

// One controller instance made through a loaded descriptor, destroyed with the scope.
class Instance {
 public:
  Instance(const jointd_controller_descriptor& d, double period_s) : d_(d) {
    const jointd_create_info info{"test_joint", period_s};
    self_ = d_.create(&info);
  }
  ~Instance() {
    if (self_ != nullptr) d_.destroy(self_);
  }
  Instance(const Instance&) = delete;
  Instance& operator=(const Instance&) = delete;
  void* get() const { return self_; }

  // "" on success, else the controller's message.
  std::string configure(const std::vector<double>& values) {
    std::array<char, 256> err{};
    return d_.configure(self_, values.data(), err.data(), err.size()) == 0 ? "" : err.data();
  }

 private:
  const jointd_controller_descriptor& d_;
  void* self_ = nullptr;
};

TEST(PluginLoader, PiLoadsFromTheBuildTree) {
  const std::array dirs{kPluginDir};
  const ControllerPlugin plugin = load_controller_plugin_by_name("pi", dirs);
  EXPECT_EQ(plugin.path(), kPluginDir / "jointd_pi.so");
  const jointd_controller_descriptor& d = plugin.descriptor();
  EXPECT_STREQ(d.name, "pi");
  EXPECT_EQ(d.rate, JOINTD_RATE_JOINT);
  EXPECT_EQ(d.learner, nullptr);
  ASSERT_TRUE(find_param(d, "kp").has_value());
  EXPECT_TRUE(find_param(d, "anti_windup").has_value());
}

TEST(PluginLoader, PiRunsThroughTheAbi) {
  const std::array dirs{kPluginDir};
  const ControllerPlugin plugin = load_controller_plugin_by_name("pi", dirs);
  const jointd_controller_descriptor& d = plugin.descriptor();
  Instance pi(d, 0.004);
  ASSERT_NE(pi.get(), nullptr);

  std::vector<double> values = default_param_values(d);
  const std::size_t kp = *find_param(d, "kp");
  values[kp] = 120.0;  // bypasses the helper's check: configure must refuse it itself
  EXPECT_EQ(pi.configure(values), "pi.kp: 120 is outside [0, 100] V/(rad/s)");
  values[kp] = 8.0;
  ASSERT_EQ(pi.configure(values), "");

  d.activate(pi.get());
  jointd_joint_signals io{};
  io.velocity_setpoint = 1.0;
  io.velocity_measured = 0.25;
  d.update(pi.get(), &io);
  EXPECT_DOUBLE_EQ(io.motor_command, 8.0 * 0.75);  // first tick after activate: Kp·e only
  d.update(pi.get(), &io);
  EXPECT_GT(io.motor_command, 8.0 * 0.75);  // the integral has started

  // A gain change through set_params is bumpless: the output continues from where it was.
  const double before = io.motor_command;
  ASSERT_EQ(set_param(d, values, "kp", 16.0, ParamChange::kWhileActive), "");
  d.set_params(pi.get(), values.data());
  d.update(pi.get(), &io);
  // Same error as before, so the output moves by one integration step only (a plain Kp change
  // would have jumped by 8 · 0.75 = 6 V).
  const double ki = values[*find_param(d, "ki")];
  EXPECT_NEAR(io.motor_command, before + ki * 0.75 * 0.004, 1e-9);
  d.deactivate(pi.get());
}

#ifdef JOINTD_TEST_FAM_PLUGIN
TEST(PluginLoader, FamLoadsFromTheBuildTree) {
  const std::array dirs{kPluginDir};
  const ControllerPlugin plugin = load_controller_plugin_by_name("fam", dirs);
  const jointd_controller_descriptor& d = plugin.descriptor();
  EXPECT_STREQ(d.name, "fam");
  EXPECT_EQ(d.rate, JOINTD_RATE_TRAJECTORY);
  ASSERT_NE(d.learner, nullptr);
  Instance fam(d, 0.02);
  ASSERT_NE(fam.get(), nullptr);
  EXPECT_EQ(fam.configure(default_param_values(d)), "");
  EXPECT_GT(d.learner->state_size(fam.get()), 0u);
}
#endif

TEST(PluginLoader, MissingFileNamesThePathAndDlerror) {
  const fs::path path = kTestPluginDir / "no_such_plugin.so";
  const std::string message = refusal([&] { load_controller_plugin(path); });
  EXPECT_THAT(message, HasSubstr("cannot load controller plugin " + path.string()));
  EXPECT_THAT(message, HasSubstr("No such file or directory"));
}

TEST(PluginLoader, FileThatIsNotASharedObjectIsRefused) {
  const TempDir dir;
  const fs::path path = dir.path() / "jointd_text.so";
  // Longer than an ELF header, so the loader reads it and finds no ELF magic.
  std::ofstream(path) << std::string(256, '#') << "\nthis is a text file, not a shared object\n";
  const std::string message = refusal([&] { load_controller_plugin(path); });
  EXPECT_THAT(message, HasSubstr("cannot load controller plugin " + path.string()));
  EXPECT_THAT(message, HasSubstr("invalid ELF header"));
}

TEST(PluginLoader, UnresolvedSymbolIsRefusedAtLoad) {
  const fs::path path = kTestPluginDir / "unresolved_symbol.so";
  const std::string message = refusal([&] { load_controller_plugin(path); });
  EXPECT_THAT(message, HasSubstr("cannot load controller plugin " + path.string()));
  EXPECT_THAT(message, HasSubstr("undefined symbol: jointd_test_symbol_nowhere"));
}

TEST(PluginLoader, SharedObjectWithoutEntryPointIsRefused) {
  const fs::path path = kTestPluginDir / "no_entry.so";
  const std::string message = refusal([&] { load_controller_plugin(path); });
  EXPECT_THAT(message, HasSubstr("controller plugin " + path.string() +
                                 " does not export jointd_controller_entry: "));
  EXPECT_THAT(message, HasSubstr("undefined symbol: jointd_controller_entry"));
}

TEST(PluginLoader, WrongAbiVersionIsRefused) {
  const fs::path path = kTestPluginDir / "wrong_abi.so";
  const std::string message = refusal([&] { load_controller_plugin(path); });
  EXPECT_THAT(message, HasSubstr(path.string()));
  EXPECT_THAT(message,
              HasSubstr("ABI version found " + std::to_string(JOINTD_CONTROLLER_ABI_VERSION + 1) +
                        ", expected " + std::to_string(JOINTD_CONTROLLER_ABI_VERSION)));
}

TEST(PluginLoader, BrokenDescriptorNamesTheField) {
  const fs::path path = kTestPluginDir / "broken_descriptor.so";
  EXPECT_EQ(refusal([&] { load_controller_plugin(path); }),
            "controller plugin " + path.string() +
                ": invalid descriptor: params[0] (\"gain\"): default_value 5 is outside "
                "[min_value, max_value] = [0, 1]");
}

TEST(PluginLoader, FindLooksThroughTheFoldersInOrder) {
  const TempDir first;
  const TempDir second;
  std::ofstream(second.path() / "jointd_pi.so") << "stand-in";
  const std::array dirs{first.path(), second.path(), kPluginDir};
  EXPECT_EQ(find_controller_plugin("pi", dirs), second.path() / "jointd_pi.so");
}

TEST(PluginLoader, FindNamesEveryFolderItSearched) {
  const TempDir first;
  const TempDir second;
  const std::array dirs{first.path(), second.path()};
  EXPECT_EQ(refusal([&] { find_controller_plugin("ilc", dirs); }),
            "no controller plugin \"ilc\": jointd_ilc.so is in none of " + first.path().string() +
                ", " + second.path().string());
  EXPECT_EQ(refusal([&] { find_controller_plugin("ilc", {}); }),
            "no controller plugin \"ilc\": no folders to look for jointd_ilc.so in");
}

TEST(PluginLoader, FindRefusesANameThatIsNotAnIdentifier) {
  const std::array dirs{kPluginDir};
  EXPECT_THAT(refusal([&] { find_controller_plugin("../pi", dirs); }),
              HasSubstr("\"../pi\" is not a controller name"));
}

TEST(PluginLoader, LoadByNameChecksTheNameThePluginGivesItself) {
  const TempDir dir;
  fs::create_symlink(kPluginDir / "jointd_pi.so", dir.path() / "jointd_other.so");
  const std::array dirs{dir.path()};
  EXPECT_EQ(refusal([&] { load_controller_plugin_by_name("other", dirs); }),
            "controller plugin " + (dir.path() / "jointd_other.so").string() +
                " calls itself \"pi\", expected \"other\"");
}

bool is_mapped(const fs::path& path) {
  void* handle = dlopen(path.c_str(), RTLD_NOW | RTLD_NOLOAD);
  if (handle != nullptr) dlclose(handle);
  return handle != nullptr;
}

TEST(PluginLoader, TheLibraryStaysMappedUntilTheLastCopyGoes) {
  const fs::path path = kPluginDir / "jointd_pi.so";
  ASSERT_FALSE(is_mapped(path));
  std::optional<ControllerPlugin> copy;
  {
    const ControllerPlugin original = load_controller_plugin(path);
    copy = original;
  }
  ASSERT_TRUE(is_mapped(path));
  {
    const Instance pi(copy->descriptor(), 0.004);
    EXPECT_NE(pi.get(), nullptr);
  }
  copy.reset();
  EXPECT_FALSE(is_mapped(path));
}

// Stores an integer that names no enumerator, as a foreign plugin might; a cast would be undefined.
template <class Enum>
void store_raw(Enum& field, std::underlying_type_t<Enum> raw) {
  std::memcpy(&field, &raw, sizeof raw);
}

// Descriptor checks, one spoiled field at a time, on an in-process descriptor.
struct Spoiled {
  const char* what;
  std::function<void(test::SampleDescriptor&)> spoil;
  std::string expected;
};

TEST(DescriptorProblem, AcceptsAValidDescriptor) {
  const test::SampleDescriptor sample;
  EXPECT_EQ(descriptor_problem(sample.descriptor), "");
}

TEST(DescriptorProblem, NamesTheInvalidField) {
  static const jointd_learner_ops kLearnerWithoutRollback{
      [](const void*) -> size_t { return 0; },
      [](const void*, void*, size_t) { return 0; },
      [](void*, const void*, size_t, char*, size_t) { return 0; },
      [](void*) {},
      [](void*) {},
      nullptr,   // rollback
      nullptr};  // delay_estimate: optional
  static const char* const kOneChoice[] = {"only", nullptr};
  static const char* const kBadChoice[] = {"Slow", "fast", nullptr};
  const std::vector<Spoiled> cases{
      {"name", [](auto& s) { s.descriptor.name = "Pi"; },
       "name \"Pi\" must be lower-case letters, digits and '_'"},
      {"null name", [](auto& s) { s.descriptor.name = nullptr; },
       "name null must be lower-case letters, digits and '_'"},
      {"summary", [](auto& s) { s.descriptor.summary = nullptr; }, "summary is null"},
      {"rate", [](auto& s) { store_raw(s.descriptor.rate, 7); },
       "rate 7 is neither JOINTD_RATE_TRAJECTORY (0) nor JOINTD_RATE_JOINT (1)"},
      {"param_count", [](auto& s) { s.descriptor.param_count = JOINTD_MAX_PARAMS + 1; },
       "param_count 33 exceeds JOINTD_MAX_PARAMS (32)"},
      {"params", [](auto& s) { s.descriptor.params = nullptr; },
       "params is null but param_count is 4"},
      {"update", [](auto& s) { s.descriptor.update = nullptr; }, "update is null"},
      {"configure", [](auto& s) { s.descriptor.configure = nullptr; }, "configure is null"},
      {"learner", [](auto& s) { s.descriptor.learner = &kLearnerWithoutRollback; },
       "learner->rollback is null"},
      {"param name", [](auto& s) { s.params[1].name = "queue ticks"; },
       "params[1] (\"queue ticks\"): name \"queue ticks\" must be lower-case letters, digits and "
       "'_'"},
      {"duplicate", [](auto& s) { s.params[2].name = "gain"; },
       "params[0] and params[2] are both named \"gain\""},
      {"type", [](auto& s) { store_raw(s.params[0].type, 9); },
       "params[0] (\"gain\"): type 9 is not a jointd_param_type (0 double, 1 int, 2 bool, 3 "
       "enum)"},
      {"unit", [](auto& s) { s.params[0].unit = nullptr; },
       "params[0] (\"gain\"): unit is null (use \"\" when dimensionless)"},
      {"doc", [](auto& s) { s.params[0].doc = ""; }, "params[0] (\"gain\"): doc is empty"},
      {"default", [](auto& s) { s.params[0].default_value = 150.0; },
       "params[0] (\"gain\"): default_value 150 is outside [min_value, max_value] = [0, 100]"},
      {"min above max", [](auto& s) { s.params[0].min_value = 200.0; },
       "params[0] (\"gain\"): min_value 200 is above max_value 100"},
      {"not finite", [](auto& s) { s.params[0].max_value = 1.0 / 0.0; },
       "params[0] (\"gain\"): min_value 0, max_value inf and default_value 10 must all be finite"},
      {"int fraction", [](auto& s) { s.params[1].default_value = 2.5; },
       "params[1] (\"queue_ticks\"): min_value 0, max_value 50 and default_value 2.5 must be "
       "whole numbers"},
      {"bool range", [](auto& s) { s.params[2].max_value = 2.0; },
       "params[2] (\"frozen\"): a bool's range must be [0, 1], not [0, 2]"},
      {"enum without choices", [](auto& s) { s.params[3].choices = nullptr; },
       "params[3] (\"mode\"): choices is null for an enum"},
      {"enum count", [](auto& s) { s.params[3].choices = kOneChoice; },
       "params[3] (\"mode\"): range [0, 1] does not match the 1 choices (expected [0, 0])"},
      {"enum choice name", [](auto& s) { s.params[3].choices = kBadChoice; },
       "params[3] (\"mode\"): choices[0] \"Slow\" must be lower-case letters, digits and '_'"},
      {"choices on a double", [](auto& s) { s.params[0].choices = test::kSampleModes; },
       "params[0] (\"gain\"): choices is set, but only an enum has choices"},
      {"flags", [](auto& s) { s.params[0].flags = 0xa; },
       "params[0] (\"gain\"): flags 0xa has bits other than JOINTD_PARAM_RUNTIME, "
       "JOINTD_PARAM_LIMIT and JOINTD_PARAM_AUTO"},
      {"auto on an enum", [](auto& s) { s.params[3].flags = JOINTD_PARAM_AUTO; },
       "params[3] (\"mode\"): JOINTD_PARAM_AUTO on a parameter that is not a number"},
  };
  for (const Spoiled& c : cases) {
    test::SampleDescriptor sample;
    c.spoil(sample);
    EXPECT_EQ(descriptor_problem(sample.descriptor), c.expected) << c.what;
  }
}

}  // namespace
}  // namespace jointd::loader
