#include "client.hpp"

#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

namespace jointd::jointctl {

namespace {

std::string reason(int error) {
  return std::strerror(error);
}

}  // namespace

Client::Client(const std::filesystem::path& socket, std::chrono::milliseconds timeout)
    : socket_(socket.string()), timeout_(timeout) {
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  if (socket_.size() >= sizeof address.sun_path) {
    throw Unreachable("socket path " + socket_ + " is too long");
  }
  std::memcpy(address.sun_path, socket_.c_str(), socket_.size() + 1);
  fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw Unreachable("socket: " + reason(errno));
  if (::connect(fd_, reinterpret_cast<const sockaddr*>(&address), sizeof address) != 0) {
    const int error = errno;
    ::close(fd_);
    fd_ = -1;
    throw Unreachable("cannot connect to " + socket_ + ": " + reason(error) +
                      (error == ENOENT || error == ECONNREFUSED ? " (is jointd running?)" : ""));
  }
}

Client::~Client() {
  if (fd_ >= 0) ::close(fd_);
}

void Client::send_line(const std::string& line) {
  std::string out = line + "\n";
  std::size_t sent = 0;
  while (sent < out.size()) {
    const ssize_t n = ::send(fd_, out.data() + sent, out.size() - sent, MSG_NOSIGNAL);
    if (n < 0) {
      if (errno == EINTR) continue;
      throw Unreachable("sending to " + socket_ + ": " + reason(errno));
    }
    sent += static_cast<std::size_t>(n);
  }
}

std::optional<std::string> Client::read_line(std::optional<std::chrono::milliseconds> timeout) {
  for (;;) {
    if (const std::size_t newline = inbox_.find('\n'); newline != std::string::npos) {
      std::string line = inbox_.substr(0, newline);
      inbox_.erase(0, newline + 1);
      return line;
    }
    pollfd ready{fd_, POLLIN, 0};
    const int waited = ::poll(&ready, 1, timeout ? static_cast<int>(timeout->count()) : -1);
    if (waited < 0) {
      if (errno == EINTR) continue;
      throw Unreachable("waiting for " + socket_ + ": " + reason(errno));
    }
    if (waited == 0) {
      throw Unreachable("no answer from " + socket_ + " within " +
                        std::to_string(timeout->count()) + " ms");
    }
    char buffer[16384];
    const ssize_t got = ::recv(fd_, buffer, sizeof buffer, 0);
    if (got < 0) {
      if (errno == EINTR) continue;
      if (errno == ECONNRESET) return std::nullopt;
      throw Unreachable("reading from " + socket_ + ": " + reason(errno));
    }
    if (got == 0) return std::nullopt;
    inbox_.append(buffer, static_cast<std::size_t>(got));
  }
}

nlohmann::json Client::call(const std::string& method, const nlohmann::json& params) {
  const std::int64_t id = next_id_++;
  nlohmann::json request{{"jsonrpc", "2.0"}, {"id", id}, {"method", method}};
  if (!params.is_null()) request["params"] = params;
  std::optional<Unreachable> send_failed;
  try {
    send_line(request.dump());
  } catch (const Unreachable& e) {
    send_failed = e;  // a refused connection is closed at once: its reason may still be there
  }
  for (;;) {
    const std::optional<std::string> line = read_line(timeout_);
    if (!line && send_failed) throw *send_failed;
    if (!line) throw Unreachable("jointd closed the connection without answering");
    nlohmann::json message = nlohmann::json::parse(*line, nullptr, false);
    if (message.is_discarded()) throw Unreachable("jointd sent a line that is not JSON: " + *line);
    // A refusal of the connection itself (peer not allowed, too many clients) has a null id.
    if (message.contains("id") && (message["id"] == id || message["id"].is_null())) return message;
  }
}

}  // namespace jointd::jointctl
