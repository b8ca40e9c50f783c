#include <jointd/socketcan/transport.hpp>

#include <jointd/rt/syscall_filter.hpp>

#include <linux/can/error.h>
#include <linux/can/raw.h>
#include <net/if.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <system_error>
#include <vector>

namespace jointd::socketcan {

namespace {

// A refusal by the unit's system call filter says so before the errno's own text.
[[noreturn]] void fail(const std::string& what) {
  const int error = errno;
  throw std::system_error(
      error, std::generic_category(),
      error == rt::kSyscallFilterErrno ? what + ": " + rt::describe_errno(error) : what);
}

// Both kinds of frame socket: the CAN one adds the drop counter carried with each frame.
class FrameSocket final : public Transport {
 public:
  FrameSocket(int fd, bool can) : fd_(fd), can_(can) {}
  ~FrameSocket() override { ::close(fd_); }
  FrameSocket(const FrameSocket&) = delete;
  FrameSocket& operator=(const FrameSocket&) = delete;

  SendResult send(const can_frame& frame) noexcept override {
    const ssize_t sent = ::send(fd_, &frame, sizeof frame, MSG_DONTWAIT | MSG_NOSIGNAL);
    if (sent == static_cast<ssize_t>(sizeof frame)) return SendResult::kSent;
    if (sent < 0 && (errno == ENOBUFS || errno == EAGAIN)) return SendResult::kDropped;
    if (sent < 0 && errno == ENETDOWN) return SendResult::kNetworkDown;
    return SendResult::kFailed;
  }

  ReceiveResult receive(can_frame& frame) noexcept override {
    iovec data{&frame, sizeof frame};
    msghdr message{};
    message.msg_iov = &data;
    message.msg_iovlen = 1;
    if (can_) {
      message.msg_control = control_;
      message.msg_controllen = sizeof control_;
    }
    const ssize_t got = ::recvmsg(fd_, &message, MSG_DONTWAIT);
    if (got < 0) {
      if (errno == EAGAIN || errno == EINTR) return ReceiveResult::kEmpty;
      return errno == ENETDOWN ? ReceiveResult::kNetworkDown : ReceiveResult::kFailed;
    }
    if (got == 0 && !can_) return ReceiveResult::kFailed;  // the peer closed its end
    if (can_) read_drop_count(message);
    if (got != static_cast<ssize_t>(sizeof frame))
      return ReceiveResult::kEmpty;  // CAN FD: not ours
    return ReceiveResult::kFrame;
  }

  bool wait(const timespec& deadline) noexcept override {
    for (;;) {
      const timespec now = monotonic_now();
      timespec left{deadline.tv_sec - now.tv_sec, deadline.tv_nsec - now.tv_nsec};
      if (left.tv_nsec < 0) {
        left.tv_nsec += 1'000'000'000;
        --left.tv_sec;
      }
      if (left.tv_sec < 0) return false;
      pollfd readable{fd_, POLLIN, 0};
      const int ready = ::ppoll(&readable, 1, &left, nullptr);
      if (ready > 0) return true;
      if (ready == 0) return false;
      if (errno != EINTR) return false;
    }
  }

  std::uint64_t receive_overflows() const noexcept override { return overflows_; }

 private:
  void read_drop_count(msghdr& message) noexcept {
    for (cmsghdr* c = CMSG_FIRSTHDR(&message); c != nullptr; c = CMSG_NXTHDR(&message, c)) {
      if (c->cmsg_level == SOL_SOCKET && c->cmsg_type == SO_RXQ_OVFL) {
        std::uint32_t dropped = 0;
        std::memcpy(&dropped, CMSG_DATA(c), sizeof dropped);
        overflows_ = dropped;  // the kernel's running count for this socket
      }
    }
  }

  int fd_;
  bool can_;
  std::uint64_t overflows_ = 0;
  alignas(cmsghdr) unsigned char control_[CMSG_SPACE(sizeof(std::uint32_t))];
};

}  // namespace

std::unique_ptr<Transport> open_can_socket(const std::string& interface,
                                           std::span<const canid_t> ids) {
  const int fd = ::socket(PF_CAN, SOCK_RAW | SOCK_NONBLOCK | SOCK_CLOEXEC, CAN_RAW);
  if (fd < 0) fail("socket(PF_CAN, SOCK_RAW, CAN_RAW)");
  auto transport = std::make_unique<FrameSocket>(fd, true);

  std::vector<can_filter> filters;
  for (canid_t id : ids) filters.push_back({id, CAN_SFF_MASK | CAN_EFF_FLAG | CAN_RTR_FLAG});
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_FILTER, filters.data(),
                   static_cast<socklen_t>(filters.size() * sizeof(can_filter))) != 0) {
    fail("setsockopt(CAN_RAW_FILTER)");
  }
  const can_err_mask_t errors =
      CAN_ERR_TX_TIMEOUT | CAN_ERR_CRTL | CAN_ERR_TRX | CAN_ERR_BUSOFF | CAN_ERR_RESTARTED;
  if (::setsockopt(fd, SOL_CAN_RAW, CAN_RAW_ERR_FILTER, &errors, sizeof errors) != 0) {
    fail("setsockopt(CAN_RAW_ERR_FILTER)");
  }
  const int on = 1;
  if (::setsockopt(fd, SOL_SOCKET, SO_RXQ_OVFL, &on, sizeof on) != 0) {
    fail("setsockopt(SO_RXQ_OVFL)");
  }
  const unsigned index = ::if_nametoindex(interface.c_str());
  if (index == 0) fail("CAN interface '" + interface + "'");
  sockaddr_can address{};
  address.can_family = AF_CAN;
  address.can_ifindex = static_cast<int>(index);
  if (::bind(fd, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    fail("bind to CAN interface '" + interface + "'");
  }
  return transport;
}

std::unique_ptr<Transport> adopt_frame_socket(int fd) {
  return std::make_unique<FrameSocket>(fd, false);
}

std::pair<int, int> make_frame_socketpair() {
  int ends[2];
  if (::socketpair(AF_UNIX, SOCK_SEQPACKET | SOCK_NONBLOCK | SOCK_CLOEXEC, 0, ends) != 0) {
    fail("socketpair(AF_UNIX, SOCK_SEQPACKET)");
  }
  return {ends[0], ends[1]};
}

std::size_t send_now(Transport& bus, std::span<const can_frame> frames, int attempts) noexcept {
  constexpr timespec kQueueDrains{0, 1'000'000};
  std::size_t sent = 0;
  for (const can_frame& frame : frames) {
    for (int attempt = 1; attempt <= attempts; ++attempt) {
      const SendResult result = bus.send(frame);
      if (result == SendResult::kSent) ++sent;
      if (result != SendResult::kDropped) break;
      ::nanosleep(&kQueueDrains, nullptr);
    }
  }
  return sent;
}

timespec monotonic_now() noexcept {
  timespec now{};
  ::clock_gettime(CLOCK_MONOTONIC, &now);
  return now;
}

timespec after(const timespec& from, double seconds) noexcept {
  const auto nanoseconds = static_cast<long long>(seconds * 1e9);
  timespec at{from.tv_sec + static_cast<time_t>(nanoseconds / 1'000'000'000),
              from.tv_nsec + static_cast<long>(nanoseconds % 1'000'000'000)};
  if (at.tv_nsec >= 1'000'000'000) {
    at.tv_nsec -= 1'000'000'000;
    ++at.tv_sec;
  }
  return at;
}

}  // namespace jointd::socketcan
