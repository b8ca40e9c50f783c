// The socketcan backend on real Linux CAN, run inside the qemu guest by scripts/vcan-test.sh: the
// board-process tests of tests/can over vcan0 (raw CAN sockets, CAN_RAW_FILTER, the error mask,
// SO_RXQ_OVFL), plus what only a kernel bus shows: foreign identifiers and bus errors filtered
// out, and ENOBUFS from a tbf queue dropping frames without ever blocking the loop.
#include <gtest/gtest.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdlib>
#include <stdexcept>

#include "board_process.hpp"

namespace jointd::can_test {

BusUnderTest bus_under_test() {
  const char* interface = std::getenv("JOINTD_CAN_INTERFACE");
  if (interface == nullptr || *interface == '\0') {
    throw std::runtime_error(
        "JOINTD_CAN_INTERFACE is not set: run this through scripts/vcan-test.sh");
  }
  // An emulated machine is slow and its clock jumps: wide deadlines, the same logic.
  return BusUnderTest{interface, 0.2, 0.2, 5};
}

namespace {

// A raw CAN socket of the test's own, to put foreign traffic on the bus.
class Intruder {
 public:
  explicit Intruder(const std::string& interface) : fd_(::socket(PF_CAN, SOCK_RAW, CAN_RAW)) {
    if (fd_ < 0) throw std::runtime_error("socket(PF_CAN)");
    sockaddr_can address{};
    address.can_family = AF_CAN;
    address.can_ifindex = static_cast<int>(::if_nametoindex(interface.c_str()));
    if (::bind(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) {
      throw std::runtime_error("bind");
    }
  }
  ~Intruder() { ::close(fd_); }
  void send(canid_t id, std::uint8_t length) {
    can_frame frame{};
    frame.can_id = id;
    frame.len = length;
    ASSERT_EQ(::write(fd_, &frame, sizeof frame), static_cast<ssize_t>(sizeof frame));
  }

 private:
  int fd_;
};

// iproute2's tc (JOINTD_TC: the guest's busybox shell would pick its own applet by name).
int tc(const std::string& arguments) {
  const char* program = std::getenv("JOINTD_TC");
  const int status = std::system(((program ? program : "tc") + (" " + arguments)).c_str());
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

}  // namespace

TEST_F(BoardProcessTest, ForeignIdentifiersAndBusErrorsAreFilteredOut) {
  arm();
  tick(5);
  Intruder intruder(bus_.interface);
  intruder.send(0x123, 8);                 // not a board's identifier
  intruder.send(CAN_EFF_FLAG | 0x182, 8);  // a status identifier, extended
  intruder.send(CAN_ERR_FLAG | CAN_ERR_BUSERROR | CAN_ERR_PROT, CAN_ERR_DLC);  // floods: left out
  intruder.send(CAN_ERR_FLAG | CAN_ERR_ACK, CAN_ERR_DLC);
  tick(5);
  const socketcan::HostCounters counters = backend_->counters();
  EXPECT_EQ(counters.unknown_frames, 0u);
  EXPECT_EQ(counters.error_frames, 0u);
  EXPECT_EQ(backend_->mode(), socketcan::HostMode::kArmed);

  intruder.send(CAN_ERR_FLAG | CAN_ERR_CRTL, CAN_ERR_DLC);  // asked for: a controller report
  tick(5);
  EXPECT_EQ(backend_->counters().error_frames, 1u);
}

TEST_F(BoardProcessTest, EnobufsDropsFramesCountsThemAndNeverBlocks) {
  arm();
  tick(5);
  // 1 kbit/s drains about 8 frames a second: fewer than the host sends even when every tick waits
  // out its 0.2 s deadline (a command frame per board, 30 a second). At 8 kbit/s the two balanced
  // on a slow emulator and nothing overflowed.
  ASSERT_EQ(tc("qdisc add dev " + bus_.interface + " root tbf rate 1kbit burst 64 limit 64"), 0);
  const int dropped = ticks_until([this] { return backend_->counters().sends_dropped > 0; }, 500);
  EXPECT_GT(dropped, 0) << "the full queue refused frames with ENOBUFS";
  const int safe =
      ticks_until([this] { return backend_->mode() != socketcan::HostMode::kArmed; }, 500);
  EXPECT_GE(safe, 0) << "commands that never left: the boards fell silent, the host went safe";
  std::uint64_t lost = 0;
  for (const hal::BoardHealth& board : health_) lost += board.frames_lost;
  EXPECT_GT(lost, 0u);
  ASSERT_EQ(tc("qdisc del dev " + bus_.interface + " root"), 0);
  const int back = ticks_until(
      [this] { return backend_->mode() == socketcan::HostMode::kArmed && every_board_armed(); },
      2000);
  EXPECT_GT(back, 0) << "not back once the queue drained";
}

}  // namespace jointd::can_test
