// motion.start: unset, a backend that drives real hardware waits for an operator (on_request) and
// a simulated one starts by itself (auto); set, it is what the file says, either way.
#include <gtest/gtest.h>
#include <unistd.h>
#include <jointd/hal/mock_backend.hpp>

#include <filesystem>
#include <fstream>
#include <string>

#include "app/daemon_app.hpp"

namespace jointd {
namespace {

// The mock backend, claiming to drive hardware as socketcan does.
class HardwareLike final : public hal::Backend {
 public:
  HardwareLike() : inner_(hal::make_mock_backend()) {}
  void configure(const settings::ConfigSource& config) override { inner_->configure(config); }
  std::span<const hal::JointInfo> joints() const override { return inner_->joints(); }
  std::size_t board_count() const override { return inner_->board_count(); }
  double period() const override { return inner_->period(); }
  void read(hal::StateFrame& out) noexcept override { inner_->read(out); }
  void write(const hal::CommandFrame& commands) noexcept override { inner_->write(commands); }
  void request_arm() noexcept override { inner_->request_arm(); }
  void request_disarm() noexcept override { inner_->request_disarm(); }
  std::string arming_refusal() const override { return inner_->arming_refusal(); }
  hal::Drives drives() const noexcept override { return inner_->drives(); }
  bool drives_hardware() const noexcept override { return true; }

 private:
  std::unique_ptr<hal::Backend> inner_;
};

config::MotionStart motion_start(const std::string& backend, const std::string& motion) {
  const auto file = std::filesystem::temp_directory_path() /
                    ("jointd-motion-start-" + std::to_string(::getpid()) + ".yaml");
  std::ofstream(file) << "include: " << JOINTD_SOURCE_DIR
                      << "/tests/daemon/configs/mock_crouch.yaml\n"
                      << "hal: {backend: " << backend << "}\n"
                      << motion;
  hal::Registry registry;
  registry.add("mock", [] { return hal::make_mock_backend(); });
  registry.add("hardware", [] { return std::make_unique<HardwareLike>(); });
  app::RunOptions options;
  options.config = file;
  options.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
  const config::MotionStart start = app::assemble(options, registry).motion_start;
  std::filesystem::remove(file);
  return start;
}

TEST(MotionStart, UnsetItWaitsOnHardwareAndStartsBySelfInSimulation) {
  EXPECT_EQ(motion_start("hardware", ""), config::MotionStart::kOnRequest);
  EXPECT_EQ(motion_start("mock", ""), config::MotionStart::kAuto);
}

TEST(MotionStart, SetItIsWhatTheFileSays) {
  EXPECT_EQ(motion_start("hardware", "motion: {start: auto}\n"), config::MotionStart::kAuto);
  EXPECT_EQ(motion_start("mock", "motion: {start: on_request}\n"), config::MotionStart::kOnRequest);
}

}  // namespace
}  // namespace jointd
