// The board-process tests over a socketpair(AF_UNIX, SOCK_SEQPACKET) on this host.
#include "board_process.hpp"

namespace jointd::can_test {

BusUnderTest bus_under_test() {
  return BusUnderTest{};
}

}  // namespace jointd::can_test
