// The RT thread allocates nothing more with a Foxglove client attached: a whole daemon — the mock
// backend in real time, the live view on a loopback port with the robot's URDF — runs in this
// process under the counting allocator, its RT thread marked at its first read of the HAL, while
// Foxglove's own client (@foxglove/ws-protocol, subscribe_all.mjs) subscribes to every channel
// and decodes what comes, and stops the daemon (SIGTERM) once it has seen two cycles.
#include <gtest/gtest.h>

#include <jointd/hal/mock_backend.hpp>
#include <nlohmann/json.hpp>

#include <netinet/in.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <string>
#include <thread>

#include "allocation_counter.hpp"
#include "app/daemon_app.hpp"

extern char** environ;

namespace jointd {
namespace {

// The mock backend; the thread that reads it other than the one that built it — prepare() reads
// on the main thread — is the RT thread, and its allocations are counted from its first read.
class RtMarkingBackend final : public hal::Backend {
 public:
  explicit RtMarkingBackend(std::unique_ptr<hal::Backend> inner) : inner_(std::move(inner)) {}
  void configure(const settings::ConfigSource& config) override { inner_->configure(config); }
  std::span<const hal::JointInfo> joints() const override { return inner_->joints(); }
  std::size_t board_count() const override { return inner_->board_count(); }
  std::span<const hal::FootInfo> feet() const override { return inner_->feet(); }
  double period() const override { return inner_->period(); }
  void read(hal::StateFrame& out) noexcept override {
    if (std::this_thread::get_id() != builder_) {
      test::count_allocations_on_this_thread();
      rt_reads.fetch_add(1, std::memory_order_relaxed);
    }
    inner_->read(out);
  }

  static inline std::atomic<std::uint64_t> rt_reads{0};
  void write(const hal::CommandFrame& commands) noexcept override { inner_->write(commands); }
  void advance() noexcept override { inner_->advance(); }
  void request_arm() noexcept override { inner_->request_arm(); }
  void request_disarm() noexcept override { inner_->request_disarm(); }
  std::string arming_refusal() const override { return inner_->arming_refusal(); }
  hal::Drives drives() const noexcept override { return inner_->drives(); }

 private:
  std::unique_ptr<hal::Backend> inner_;
  std::thread::id builder_ = std::this_thread::get_id();
};

int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in address{};
  address.sin_family = AF_INET;
  address.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t size = sizeof address;
  ::bind(fd, reinterpret_cast<sockaddr*>(&address), size);
  ::getsockname(fd, reinterpret_cast<sockaddr*>(&address), &size);
  ::close(fd);
  return ntohs(address.sin_port);
}

TEST(LiveViewAllocation, TheRtThreadAllocatesNothingWithAFoxgloveClientAttached) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / ("jointd-live-alloc-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const int port = free_port();
  const std::filesystem::path source(JOINTD_SOURCE_DIR);
  app::RunOptions options;
  options.config = dir / "live.yaml";
  options.plugin_dirs = {JOINTD_PLUGIN_BUILD_DIR};
  std::ofstream(options.config) << "include: " << (source / "tests/daemon/configs/mock_crouch.yaml")
                                << "\ndaemon:\n  lock_memory: false\n  foxglove: {listen: "
                                   "127.0.0.1:"
                                << port << "}\nhal: {urdf: " << (source / "config/guroo.urdf")
                                << "}\n";

  const std::string counts_file = (dir / "counts.json").string();
  const std::string port_text = std::to_string(port);
  std::string node = JOINTD_NODE, script = JOINTD_SUBSCRIBE_ALL, cycles = "2";
  char* argv[] = {node.data(),
                  script.data(),
                  const_cast<char*>(port_text.c_str()),
                  cycles.data(),
                  const_cast<char*>(counts_file.c_str()),
                  nullptr};
  pid_t client = 0;
  ASSERT_EQ(::posix_spawn(&client, node.c_str(), nullptr, nullptr, argv, environ), 0);

  hal::Registry backends;
  backends.add("mock", [] { return std::make_unique<RtMarkingBackend>(hal::make_mock_backend()); });
  const int exit_code = app::run_daemon(options, backends);  // until the client's SIGTERM
  int status = 0;
  ASSERT_EQ(::waitpid(client, &status, 0), client);
  EXPECT_EQ(exit_code, app::kExitOk);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the client failed";
  EXPECT_GT(RtMarkingBackend::rt_reads.load(), 250u) << "the RT thread was never marked";

  const nlohmann::json counts = nlohmann::json::parse(std::ifstream(counts_file));
  for (const char* topic : {"/jointd/joints", "/jointd/cycles", "/jointd/log", "/jointd/health",
                            "/jointd/transforms", "/robot_description"}) {
    EXPECT_GT(counts.value(topic, 0), 0) << topic;
  }
  EXPECT_EQ(test::allocations_on_marked_threads(), 0u)
      << "the RT thread allocated while a Foxglove client was attached";
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace jointd
