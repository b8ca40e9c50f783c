// The control socket tests' shared set-up: a running jointd (mock backend; real time unless a
// test says lockstep) in a folder of the test's own, a client that connects once it listens, a
// raw connection for what a well-behaved client never sends, jointctl and the shell.
#pragma once

#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <thread>
#include <vector>

#include "client.hpp"
#include "daemon_process.hpp"

namespace jointd::test {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using jointctl::Client;
using jointctl::Unreachable;
using namespace std::chrono_literals;

inline const fs::path kBaseConfig =
    fs::path(JOINTD_SOURCE_DIR) / "tests/control/configs/control_mock.yaml";

// Socket paths must stay under 108 bytes: short folder names.
class TempDir {
 public:
  TempDir() {
    static int counter = 0;
    path_ = fs::temp_directory_path() /
            ("jdc-" + std::to_string(::getpid()) + "-" + std::to_string(counter++));
    fs::remove_all(path_);
    fs::create_directories(path_);
    fs::permissions(path_, fs::perms::owner_all | fs::perms::group_exec | fs::perms::others_exec);
  }
  ~TempDir() { fs::remove_all(path_); }
  const fs::path& path() const { return path_; }
  fs::path socket() const { return path_ / "control.sock"; }
  fs::path state() const { return path_ / "state"; }
  fs::path table() const { return state() / "crouch/knee.fam.table"; }

  // The test config: the mock joints, this folder's socket and state, and `daemon` and `rest`
  // YAML added under the daemon section and at the top level.
  fs::path config(const std::string& daemon = "", const std::string& rest = "") const {
    const fs::path file = path_ / "jointd.yaml";
    std::ofstream(file) << "include: " << kBaseConfig.string() << "\n"
                        << "daemon:\n  state_dir: " << state().string() << "\n  control:\n"
                        << "    socket: " << socket().string() << "\n"
                        << daemon << rest;
    return file;
  }

 private:
  fs::path path_;
};

// jointd on `config` with `extra` arguments, its output in a log in the test's folder.
class Daemon : public jointd::test::DaemonProcess {
 public:
  Daemon(const TempDir& dir, const fs::path& config, std::vector<std::string> extra = {})
      : DaemonProcess(arguments(config, std::move(extra)),
                      dir.path() / ("jointd-" + std::to_string(runs_++) + ".log")) {}

 private:
  static std::vector<std::string> arguments(const fs::path& config,
                                            std::vector<std::string> extra) {
    extra.insert(extra.begin(), {"--config", config.string()});
    return extra;
  }
  static inline int runs_ = 0;
};

// Connects once the daemon listens (it binds before arming; give it a few seconds).
inline std::unique_ptr<Client> connect(const fs::path& socket) {
  for (int attempt = 0; attempt < 200; ++attempt) {
    try {
      return std::make_unique<Client>(socket, 5000ms);
    } catch (const Unreachable&) {
      std::this_thread::sleep_for(25ms);
    }
  }
  ADD_FAILURE() << "jointd did not listen on " << socket;
  return nullptr;
}

inline const Json& result_of(const Json& response) {
  EXPECT_TRUE(response.contains("result")) << response;
  return response.contains("result") ? response["result"] : response;
}

inline std::uint64_t ticks(Client& client) {
  return result_of(client.call("stats"))["ticks"];
}

// Blocks until the loop has run `time_s` seconds.
inline void wait_for_time(Client& client, double time_s) {
  while (result_of(client.call("stats"))["time_s"].get<double>() < time_s) {
    std::this_thread::sleep_for(20ms);
  }
}

// A raw connection for what a well-behaved client never sends.
class RawConnection {
 public:
  explicit RawConnection(const fs::path& socket) {
    fd_ = ::socket(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0);
    sockaddr_un address{};
    address.sun_family = AF_UNIX;
    std::strncpy(address.sun_path, socket.c_str(), sizeof address.sun_path - 1);
    EXPECT_EQ(::connect(fd_, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
    timeval timeout{30, 0};  // generous: CI machines are shared and slow
    ::setsockopt(fd_, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  }
  ~RawConnection() { close(); }
  void close() {
    if (fd_ >= 0) ::close(fd_);
    fd_ = -1;
  }
  // Sends what it can; false once the daemon stopped taking it (it closed the connection).
  bool send(std::string_view bytes) {
    while (!bytes.empty()) {
      const ssize_t n = ::send(fd_, bytes.data(), bytes.size(), MSG_NOSIGNAL);
      if (n <= 0) return false;
      bytes.remove_prefix(static_cast<std::size_t>(n));
    }
    return true;
  }
  // The next line, or "" at end of stream (also after a reset).
  std::string line() {
    for (;;) {
      if (const auto newline = inbox_.find('\n'); newline != std::string::npos) {
        std::string line = inbox_.substr(0, newline);
        inbox_.erase(0, newline + 1);
        return line;
      }
      char buffer[4096];
      const ssize_t n = ::recv(fd_, buffer, sizeof buffer, 0);
      if (n <= 0) return {};
      inbox_.append(buffer, static_cast<std::size_t>(n));
    }
  }
  bool closed_by_peer() {
    char byte;
    return ::recv(fd_, &byte, 1, 0) <= 0;
  }

 private:
  int fd_ = -1;
  std::string inbox_;
};

inline int error_code_of(const std::string& line) {
  const Json message = Json::parse(line, nullptr, false);
  if (message.is_discarded() || !message.contains("error")) return 0;
  return message["error"]["code"].get<int>();
}

// `command`'s exit code and standard output.
inline Outcome run_shell(const std::string& command) {
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = ::pclose(pipe);
  return Outcome{WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

// jointctl's exit code and output (its standard error too) on `socket`.
inline Outcome run_jointctl(const fs::path& socket, const std::string& args) {
  return run_shell(std::string(JOINTCTL_BINARY) + " --socket " + socket.string() + " " + args +
                   " 2>&1");
}

// jointctl `args` on `socket` exits with `code` and prints `words` (among other things); what it
// printed.
inline std::string expect_jointctl(const fs::path& socket, const std::string& args, int code,
                                   const std::string& words) {
  const Outcome out = run_jointctl(socket, args);
  EXPECT_EQ(out.exit_code, code) << "jointctl " << args << "\n" << out.output;
  EXPECT_NE(out.output.find(words), std::string::npos) << "jointctl " << args << "\n" << out.output;
  return out.output;
}

// The output of a shell command (its standard error too).
inline std::string shell(const std::string& command) {
  return run_shell(command + " 2>&1").output;
}

// Blocks until `stats` satisfies `done` (the daemon runs in real time), at most 10 s.
template <class Done>
Json stats_when(Client& client, Done done) {
  const auto give_up = std::chrono::steady_clock::now() + 10s;
  Json stats = result_of(client.call("stats"));
  while (!done(stats) && std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(20ms);
    stats = result_of(client.call("stats"));
  }
  return stats;
}

}  // namespace jointd::test
