// The socketcan backend against the can_board_sim process, over whatever bus a test binary gives
// (a socketpair here, vcan0 in the qemu test). Behaviour only: timing on a shared machine or in an
// emulator means nothing, so deadlines are generous and nothing is timed.
#pragma once

#include <gtest/gtest.h>
#include <jointd/socketcan/socketcan_backend.hpp>

#include <filesystem>
#include <memory>
#include <string>
#include <vector>

namespace jointd::can_test {

// How a test binary connects the two sides.
struct BusUnderTest {
  std::string interface;  // the CAN interface, or empty for a socketpair
  // The host waits this long for replies, so the boards' clock must not tick faster than that
  // while they wait for commands, or their watchdogs would trip in every slow exchange.
  double reply_timeout_s = 0.05;
  double board_idle_period_s = 0.05;
  std::uint32_t watchdog_ticks = 5;
};
BusUnderTest bus_under_test();  // defined by each test binary

// A running can_board_sim, fed fault lines on its standard input.
class BoardProcess {
 public:
  BoardProcess(const std::filesystem::path& config, const BusUnderTest& bus, int socket_fd);
  ~BoardProcess();
  void send(const std::string& line);

 private:
  int pid_ = -1;
  int control_ = -1;
};

class BoardProcessTest : public ::testing::Test {
 protected:
  void SetUp() override;
  void TearDown() override;

  void arm();
  void tick(int count = 1);
  bool any_fault_seen() const;  // a stale board or a fault bit beyond a warning
  bool every_replying_board_disarmed() const;
  bool every_board_armed() const;
  // Ticks until `done` holds, at most `limit`; -1 if it never did.
  template <class Done>
  int ticks_until(Done&& done, int limit) {
    for (int t = 1; t <= limit; ++t) {
      tick();
      if (done()) return t;
    }
    return -1;
  }
  // Injects `fault`, then checks: safe within 2 ticks of the first sign, armed again after it.
  void expect_safe_and_recovered(const std::string& fault);

  BusUnderTest bus_;
  std::filesystem::path dir_;
  std::unique_ptr<socketcan::SocketCanBackend> backend_;
  std::unique_ptr<BoardProcess> boards_;
  std::vector<hal::JointState> joints_;
  std::vector<hal::BoardHealth> health_;
  hal::StateFrame frame_;
  std::vector<double> commands_;
};

}  // namespace jointd::can_test
