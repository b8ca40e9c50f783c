// A blocking client of jointd's control socket: one JSON-RPC 2.0 message per line. Used by
// jointctl and by the tests that drive a running daemon.
#pragma once

#include <nlohmann/json.hpp>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <stdexcept>
#include <string>

namespace jointd::jointctl {

// The daemon could not be reached, hung up, or did not answer in time.
class Unreachable : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class Client {
 public:
  // Connects; throws Unreachable naming the socket and the reason.
  Client(const std::filesystem::path& socket, std::chrono::milliseconds timeout);
  ~Client();
  Client(const Client&) = delete;
  Client& operator=(const Client&) = delete;

  // Sends a request and returns its response message ("result" or "error" inside), skipping
  // notifications that arrive before it. Throws Unreachable.
  nlohmann::json call(const std::string& method, const nlohmann::json& params = nullptr);

  // Sends one raw line ('\n' added).
  void send_line(const std::string& line);
  // The next message as text, waiting at most `timeout` (forever when nullopt); nullopt when the
  // daemon closed the connection. Throws Unreachable on a timeout or an error.
  std::optional<std::string> read_line(std::optional<std::chrono::milliseconds> timeout);

 private:
  std::string socket_;
  std::chrono::milliseconds timeout_;
  int fd_ = -1;
  std::string inbox_;
  std::int64_t next_id_ = 1;
};

}  // namespace jointd::jointctl
