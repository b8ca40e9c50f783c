// FAM table files through the plugin ABI: a learned table saved atomically and loaded into a fresh
// instance gives the same corrections; truncated, corrupted and mismatching files are refused
// with their reason and leave the table as it was; checkpoint and roll-back restore a table. The
// learner ops (the RT thread's side) only copy: the checksum is the daemon's (learned::seal,
// learned::check_sealed), off the RT thread.
#include <gtest/gtest.h>
#include <unistd.h>
#include <jointd/learned_state.hpp>
#include <jointd/persist/atomic_file.hpp>

#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include "params.hpp"
#include "plugin_loader.hpp"

namespace {

using namespace jointd;

const loader::ControllerPlugin& fam_plugin() {
  static const loader::ControllerPlugin plugin = [] {
    const std::array dirs{std::filesystem::path(JOINTD_PLUGIN_BUILD_DIR)};
    return loader::load_controller_plugin_by_name("fam", dirs);
  }();
  return plugin;
}

class Fam {
 public:
  explicit Fam(std::string joint = "l_knee_pitch",
               std::vector<std::pair<std::string, double>> overrides = {})
      : joint_(std::move(joint)), values_(loader::default_param_values(d())) {
    for (const auto& [name, value] : overrides) {
      EXPECT_EQ(loader::set_param(d(), values_, name, value), "");
    }
    const jointd_create_info info{joint_.c_str(), 0.02};
    self_ = d().create(&info);
    std::array<char, 256> err{};
    EXPECT_EQ(d().configure(self_, values_.data(), err.data(), err.size()), 0) << err.data();
    d().activate(self_);
  }
  ~Fam() { d().destroy(self_); }
  Fam(const Fam&) = delete;
  Fam& operator=(const Fam&) = delete;

  static const jointd_controller_descriptor& d() { return fam_plugin().descriptor(); }
  const jointd_learner_ops& ops() const { return *d().learner; }

  // One 50 Hz tick of a joint lagging its sine trajectory; returns the correction.
  double tick(std::uint32_t flags = JOINTD_SIGNAL_MOTION_ACTIVE) {
    const double phase = double(tick_ % 200) / 200.0;
    jointd_joint_signals io{};
    io.phase = phase;
    io.motion_period_s = 4.0;
    io.position_desired = 0.05 * std::sin(2 * std::numbers::pi * phase);
    io.position_measured = 0.05 * std::sin(2 * std::numbers::pi * (phase - 0.03));
    io.flags = flags;
    d().update(self_, &io);
    ++tick_;
    return io.position_correction;
  }
  // Corrections over one cycle with learning frozen (the table only applied).
  std::vector<double> corrections() {
    std::vector<double> out;
    const std::uint64_t saved = tick_;
    tick_ = 0;
    for (int i = 0; i < 200; ++i) {
      out.push_back(tick(JOINTD_SIGNAL_MOTION_ACTIVE | JOINTD_SIGNAL_LEARNING_FROZEN));
    }
    tick_ = saved;
    return out;
  }
  // The table as the RT thread exports it (unsealed).
  std::vector<std::byte> exported_unsealed() const {
    std::vector<std::byte> blob(ops().state_size(self_));
    EXPECT_EQ(ops().export_state(self_, blob.data(), blob.size()), 0);
    return blob;
  }
  // The table as the daemon writes it: exported, then sealed off the RT thread.
  std::vector<std::byte> exported() const {
    std::vector<std::byte> blob = exported_unsealed();
    EXPECT_TRUE(learned::seal(blob));
    return blob;
  }
  // The RT thread's import alone: "" on success, else the refusal's reason.
  std::string rt_import(const std::vector<std::byte>& blob) {
    std::array<char, 256> err{};
    const int result = ops().import_state(self_, blob.data(), blob.size(), err.data(), err.size());
    return result == 0 ? "" : std::string(err.data());
  }
  // An import as the daemon makes it: the seal checked off the RT thread, then the RT import.
  std::string import(const std::vector<std::byte>& blob) {
    std::array<char, 256> err{};
    if (!learned::check_sealed(blob, err)) return err.data();
    return rt_import(blob);
  }
  void* self() const { return self_; }

 private:
  std::string joint_;
  std::vector<double> values_;
  void* self_ = nullptr;
  std::uint64_t tick_ = 0;
};

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("jointd-fam-" + std::to_string(::getpid()) + "-" + name);
}

TEST(FamTableFile, SavedAndLoadedTableGivesTheSameCorrections) {
  Fam learned;
  for (int i = 0; i < 2000; ++i) learned.tick();
  const auto file = temp_file("knee.fam");
  persist::write_file_atomically(file, learned.exported());

  Fam fresh;
  EXPECT_EQ(fresh.import(persist::read_file(file)), "");
  EXPECT_EQ(fresh.corrections(), learned.corrections());
  const auto reference = learned.corrections();
  EXPECT_GT(*std::max_element(reference.begin(), reference.end()), 0.0);  // it did learn
  std::filesystem::remove(file);
}

TEST(FamTableFile, TruncatedCorruptedAndForeignFilesAreRefusedAndChangeNothing) {
  Fam source;
  for (int i = 0; i < 500; ++i) source.tick();
  const auto blob = source.exported();

  Fam target;
  for (int i = 0; i < 300; ++i) target.tick();
  const auto before = target.corrections();

  auto truncated = blob;
  truncated.resize(blob.size() - 8);
  EXPECT_NE(target.import(truncated).find("truncated"), std::string::npos);
  auto corrupted = blob;
  corrupted[blob.size() - 3] ^= std::byte{0x40};
  EXPECT_NE(target.import(corrupted).find("checksum"), std::string::npos);
  EXPECT_NE(
      target.import(std::vector<std::byte>(blob.begin(), blob.begin() + 40)).find("truncated"),
      std::string::npos);

  Fam other_joint("r_knee_pitch");
  EXPECT_NE(other_joint.import(blob).find("joint 'l_knee_pitch'"), std::string::npos);
  Fam other_shape("l_knee_pitch", {{"phase_sets", 18}});
  EXPECT_NE(other_shape.import(blob).find("axis 0 has 36 sets, expected 18"), std::string::npos);
  Fam other_range("l_knee_pitch", {{"error_range", 0.2}});
  EXPECT_NE(other_range.import(blob).find("range"), std::string::npos);

  auto not_finite = blob;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::memcpy(not_finite.data() + sizeof(learned::Header) + 5 * sizeof(double), &nan, sizeof nan);
  learned::seal(not_finite);
  EXPECT_NE(target.import(not_finite).find("cell 5 is not finite"), std::string::npos);

  EXPECT_EQ(target.corrections(), before);
}

// The RT side of export and import is a bounded copy: the export leaves the checksum to the daemon
// (0, unsealed) and the import checks only what is O(1) — identity, shape, size — so a payload
// whose checksum no longer matches is copied in as it is. The daemon never hands it such a blob:
// check_sealed() refuses it first (above).
TEST(FamTableFile, TheRtSideCopiesAndLeavesTheChecksumToTheDaemon) {
  Fam source;
  for (int i = 0; i < 500; ++i) source.tick();
  const std::vector<std::byte> unsealed = source.exported_unsealed();
  learned::Header header;
  std::memcpy(&header, unsealed.data(), sizeof header);
  EXPECT_EQ(header.payload_crc32, 0u) << "the RT export computed a checksum";
  const std::vector<std::byte> sealed = source.exported();
  std::memcpy(&header, sealed.data(), sizeof header);
  EXPECT_EQ(header.payload_crc32, learned::crc32(std::span(sealed).subspan(sizeof header)));

  Fam target;
  EXPECT_EQ(target.rt_import(unsealed), "") << "the RT import checked the checksum";
  EXPECT_EQ(target.corrections(), source.corrections());
}

TEST(FamTableFile, RollbackReturnsToTheCheckpointedTable) {
  Fam fam;
  for (int i = 0; i < 400; ++i) fam.tick();
  fam.ops().checkpoint(fam.self());
  const auto at_checkpoint = fam.corrections();
  for (int i = 0; i < 400; ++i) fam.tick();
  EXPECT_NE(fam.corrections(), at_checkpoint);
  fam.ops().rollback(fam.self());
  EXPECT_EQ(fam.corrections(), at_checkpoint);
  fam.ops().reset(fam.self());
  for (double c : fam.corrections()) EXPECT_EQ(c, 0.0);
}

}  // namespace
