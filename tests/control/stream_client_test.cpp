// The example client of streamed set-points (scripts/stream-motion.py) against a running jointd on
// the mock backend: it stops the daemon's motion, streams a motion file at the trajectory rate
// over the control socket and leaves the stream; every sample is accepted, the loop took them,
// and the daemon's log audits the start and the stop, not the samples.
#include <gtest/gtest.h>
#include <unistd.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>

#include "daemon_process.hpp"

namespace {

namespace fs = std::filesystem;

// What `command` printed (stdout and stderr) and its exit status.
std::pair<int, std::string> run(const std::string& command) {
  std::string output;
  FILE* pipe = ::popen((command + " 2>&1").c_str(), "r");
  std::array<char, 4096> buffer;
  while (std::fgets(buffer.data(), buffer.size(), pipe) != nullptr) output += buffer.data();
  const int status = ::pclose(pipe);
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

TEST(StreamClient, StreamsAMotionFileOverTheSocket) {
  // Socket paths must stay under 108 bytes: a short folder name.
  const fs::path dir = fs::temp_directory_path() / ("jds-" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path source(JOINTD_SOURCE_DIR);
  const fs::path config = dir / "jointd.yaml";
  std::ofstream(config) << "include: " << (source / "tests/control/configs/control_mock.yaml")
                        << "\ndaemon:\n  control:\n    socket: "
                        << (dir / "c.sock").string()
                        // A client starved for a moment on a loaded machine is not a stream
                        // that stopped (the timeout's own test is the stream service's).
                        << "\nsetpoints: {timeout_s: 5}\n";
  jointd::test::DaemonProcess daemon({"--config", config.string(), "--duration", "60"},
                                     dir / "jointd.log");
  for (int attempt = 0; attempt < 200 && !fs::exists(dir / "c.sock"); ++attempt) ::usleep(25000);

  // One cycle of the mock crouch at its own 2 s period, after the blend into its phase 0.
  const auto [status, output] =
      run("python3 " + (source / "scripts/stream-motion.py").string() + " " +
          (source / "tests/daemon/configs/mock_crouch_motion.yaml").string() + " --socket " +
          (dir / "c.sock").string() + " --cycles 1");
  ASSERT_EQ(status, 0) << output << daemon.log();
  const std::string last = output.substr(output.rfind('{'));
  const nlohmann::json stats = nlohmann::json::parse(last);
  EXPECT_EQ(stats["refused"], 0) << output;
  EXPECT_EQ(stats["state"], "off");
  // 1 s of blend (the rest posture is where the stream starts) and 2 s of the cycle at 50 Hz.
  EXPECT_EQ(stats["messages"], 150) << output;
  // Paced by the wall clock, so how many ticks took a new sample is the machine's: some, at most
  // one a message.
  const int samples = stats["samples"].get<int>();
  EXPECT_GT(samples, 0) << output;
  EXPECT_LE(samples, 150) << output;
  // The client keeps each step within half the limit (the crouch's fastest is 55 of 180 deg/s),
  // so a step is cut only where a starved client's messages met in one tick, two steps at once:
  // none when every message was a tick's own, at most one a message that shared its tick.
  EXPECT_LE(stats["slew_limited"].get<int>(), 150 - samples) << output;

  daemon.signal(SIGTERM);
  const jointd::test::Outcome out = daemon.wait();
  EXPECT_EQ(out.exit_code, 0) << out.output;
  EXPECT_NE(out.output.find("setpoints.start: set-point stream"), std::string::npos) << out.output;
  EXPECT_NE(out.output.find("stopped: 150 messages, 0 refused"), std::string::npos) << out.output;
  EXPECT_EQ(out.output.find("setpoints.send"), std::string::npos) << out.output;
  fs::remove_all(dir);
}

}  // namespace
