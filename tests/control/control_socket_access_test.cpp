// Who may use the control socket of a running jointd, run as root with a second user (nobody): a
// peer whose uid is not allowed is refused; a read-only user may read but not change, and every
// change is logged with the uid and pid that made it; read-only connections cannot take the slots
// kept for operators; an idle connection is told, closed and its slot freed.
#include <grp.h>
#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <fmt/format.h>
#include <algorithm>
#include <sstream>
#include <string>
#include <vector>

#include "control_socket_support.hpp"

namespace {

using namespace jointd::test;

// A child process that becomes nobody (uid and gid 65534, no other groups) and opens
// `connections` connections to `socket` one after another, on each sending `lines` and reading an
// answer to each; it keeps them open until release().
class Nobody {
 public:
  Nobody(const fs::path& socket, int connections, std::vector<std::string> lines)
      : expected_(connections * lines.size()) {
    int answers[2];
    int release[2];
    EXPECT_EQ(::pipe(answers), 0);
    EXPECT_EQ(::pipe(release), 0);
    pid_ = ::fork();
    if (pid_ == 0) {
      ::close(answers[0]);
      ::close(release[1]);
      run(socket, connections, lines, answers[1]);
      char byte;
      while (::read(release[0], &byte, 1) > 0) {
      }
      ::_exit(0);
    }
    ::close(answers[1]);
    ::close(release[0]);
    answers_ = answers[0];
    release_ = release[1];
  }
  ~Nobody() { release(); }

  pid_t pid() const { return pid_; }

  // The answer to each line on each connection, in order; "" where the connection was closed.
  std::vector<std::string> answers() {
    std::string text;
    char buffer[4096];
    while (static_cast<std::size_t>(std::count(text.begin(), text.end(), '\n')) < expected_) {
      const ssize_t n = ::read(answers_, buffer, sizeof buffer);
      if (n <= 0) break;
      text.append(buffer, static_cast<std::size_t>(n));
    }
    std::vector<std::string> lines;
    std::istringstream in(text);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }

  // Closes its connections and waits for it.
  void release() {
    if (pid_ <= 0) return;
    ::close(release_);
    ::close(answers_);
    ::waitpid(pid_, nullptr, 0);
    pid_ = -1;
  }

 private:
  static void run(const fs::path& socket, int connections, const std::vector<std::string>& lines,
                  int out) {
    if (::setgroups(0, nullptr) != 0 || ::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(3);
    for (int c = 0; c < connections; ++c) {
      const int fd = ::socket(AF_UNIX, SOCK_STREAM, 0);  // held open until the process ends
      sockaddr_un address{};
      address.sun_family = AF_UNIX;
      std::strncpy(address.sun_path, socket.c_str(), sizeof address.sun_path - 1);
      if (::connect(fd, reinterpret_cast<sockaddr*>(&address), sizeof address) != 0) ::_exit(4);
      std::string inbox;
      for (const std::string& line : lines) {
        // A refused peer may find the connection closed before it sends: the refusal is still
        // there to read.
        (void)::send(fd, (line + "\n").data(), line.size() + 1, MSG_NOSIGNAL);
        std::size_t newline;
        while ((newline = inbox.find('\n')) == std::string::npos) {
          char buffer[4096];
          const ssize_t n = ::recv(fd, buffer, sizeof buffer, 0);
          if (n <= 0) break;
          inbox.append(buffer, static_cast<std::size_t>(n));
        }
        const std::string answer =
            newline == std::string::npos ? std::string() : inbox.substr(0, newline);
        inbox.erase(0, newline == std::string::npos ? inbox.size() : newline + 1);
        (void)::write(out, (answer + "\n").data(), answer.size() + 1);
      }
    }
  }

  std::size_t expected_;
  pid_t pid_ = -1;
  int answers_ = -1;
  int release_ = -1;
};

const std::string kStats = R"({"jsonrpc":"2.0","id":1,"method":"stats"})";

// Nobody's `stats`: 0 answered, 1 refused with -32001 naming its uid, 2 anything else.
int stats_as_nobody(const fs::path& socket) {
  Nobody nobody(socket, 1, {kStats});
  const std::vector<std::string> answers = nobody.answers();
  if (answers.size() != 1) return 2;
  if (answers[0].find("\"result\"") != std::string::npos) return 0;
  if (error_code_of(answers[0]) == -32001 && answers[0].find("uid 65534") != std::string::npos) {
    return 1;
  }
  return 2;
}

TEST(ControlSocket, APeerWhoseUidIsNotAllowedIsRefused) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to become another user";
  for (const bool allowed : {false, true}) {
    TempDir dir;
    // The socket's group lets nobody connect at all; the allow list alone decides.
    Daemon daemon(dir,
                  dir.config(std::string("    group: 65534\n    allow_uids: []\n") +
                             (allowed ? "    allow_gids: [65534]\n" : "    allow_gids: []\n")));
    auto client = connect(dir.socket());
    ASSERT_TRUE(client);
    EXPECT_EQ(stats_as_nobody(dir.socket()), allowed ? 0 : 1) << (allowed ? "allowed" : "refused");
    EXPECT_EQ(result_of(client->call("stats"))["control"]["refused"], allowed ? 0 : 1);
    EXPECT_TRUE(fs::status(dir.socket()).permissions() ==
                (fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                 fs::perms::group_write));
    client->call("daemon.stop");
    const Outcome out = daemon.wait();
    EXPECT_EQ(out.exit_code, 0) << out.output;
    if (!allowed) {
      EXPECT_NE(out.output.find("refused uid 65534"), std::string::npos) << out.output;
    }
  }
}

TEST(ControlSocket, AReadOnlyUserMayReadButNotChangeAndEveryChangeIsLoggedWithItsPeer) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to become another user";
  const std::string set_alpha =
      R"({"jsonrpc":"2.0","id":2,"method":"params.set","params":{"joints":"knee","param":"fam.alpha","value":0.1}})";
  const std::vector<std::string> lines{kStats, set_alpha,
                                       R"({"jsonrpc":"2.0","id":3,"method":"tables.reset"})",
                                       R"({"jsonrpc":"2.0","id":4,"method":"daemon.stop"})"};
  for (const bool operator_group : {false, true}) {
    TempDir dir;
    // nobody may connect (the socket's group); with operator_group it is an operator too.
    Daemon daemon(dir, dir.config(std::string("    group: 65534\n") +
                                  (operator_group ? "    operator_group: 65534\n" : "")));
    auto client = connect(dir.socket());
    ASSERT_TRUE(client);
    Nobody nobody(dir.socket(), 1,
                  operator_group ? std::vector<std::string>{kStats, set_alpha} : lines);
    const pid_t nobody_pid = nobody.pid();
    const std::vector<std::string> answers = nobody.answers();
    nobody.release();
    ASSERT_EQ(answers.size(), operator_group ? 2u : lines.size());
    EXPECT_NE(answers[0].find("\"result\""), std::string::npos) << answers[0];
    if (operator_group) {
      EXPECT_NE(answers[1].find("\"result\""), std::string::npos) << answers[1];
    } else {
      for (std::size_t i = 1; i < answers.size(); ++i) {
        EXPECT_EQ(error_code_of(answers[i]), -32001) << answers[i];
        EXPECT_NE(answers[i].find("is for operators (root, jointd's own user (uid 0) only: "
                                  "daemon.control.operator_group is not set); uid 65534 may "
                                  "only read"),
                  std::string::npos)
            << answers[i];
      }
      EXPECT_TRUE(result_of(client->call("stats"))["running"].get<bool>());
      // The operator may.
      EXPECT_TRUE(
          client->call("params.set", {{"joints", "knee"}, {"param", "fam.alpha"}, {"value", 0.1}})
              .contains("result"));
    }
    EXPECT_EQ(result_of(client->call("params.get", {{"joints", "knee"},
                                                    {"param", "fam.alpha"}}))["params"][0]["value"],
              0.1);
    client->call("daemon.stop");
    const Outcome out = daemon.wait();
    EXPECT_EQ(out.exit_code, 0) << out.output;
    const auto logged = [&](const std::string& words) {
      EXPECT_NE(out.output.find(words), std::string::npos) << words << "\n" << out.output;
    };
    if (operator_group) {
      logged(
          fmt::format("control: uid 65534 pid {} params.set: knee fam.alpha 0.05 -> 0.1 from "
                      "tick",
                      nobody_pid));
    } else {
      logged(
          fmt::format("control: uid 65534 pid {} refused params.set: read-only peer", nobody_pid));
      logged(fmt::format("control: uid 65534 pid {} refused daemon.stop", nobody_pid));
      logged(fmt::format("control: uid 0 pid {} params.set: knee fam.alpha 0.05 -> 0.1 from tick",
                         ::getpid()));
    }
    logged(fmt::format("control: uid 0 pid {} daemon.stop: controlled stop requested", ::getpid()));
  }
}

TEST(ControlSocket, ReadOnlyConnectionsCannotTakeTheSlotsKeptForOperators) {
  if (::geteuid() != 0) GTEST_SKIP() << "needs root to become another user";
  TempDir dir;
  Daemon daemon(dir, dir.config("    group: 65534\n    max_clients: 5\n"
                                "    operator_slots: 2\n    idle_timeout_s: 0\n"));
  auto operator_client = connect(dir.socket());
  ASSERT_TRUE(operator_client);
  // nobody holds every connection it can get and sends nothing more: at most 5 - 2.
  Nobody nobody(dir.socket(), 4, {kStats});
  const std::vector<std::string> answers = nobody.answers();
  ASSERT_EQ(answers.size(), 4u);
  for (int i = 0; i < 3; ++i) EXPECT_NE(answers[i].find("\"result\""), std::string::npos);
  EXPECT_EQ(error_code_of(answers[3]), -32003) << answers[3];
  EXPECT_NE(answers[3].find("too many clients (5 at once, 2 of them kept for operators)"),
            std::string::npos)
      << answers[3];
  // Another operator still gets in, and takes the last slot.
  auto second_operator = connect(dir.socket());
  ASSERT_TRUE(second_operator);
  EXPECT_EQ(result_of(second_operator->call("stats"))["control"]["clients"], 5);
  RawConnection one_too_many(dir.socket());
  EXPECT_EQ(error_code_of(one_too_many.line()), -32003);
  nobody.release();
  operator_client->call("daemon.stop");
  EXPECT_EQ(daemon.wait().exit_code, 0);
}

TEST(ControlSocket, AnIdleConnectionIsToldAndClosedAndItsSlotFreed) {
  TempDir dir;
  Daemon daemon(dir, dir.config("    max_clients: 3\n    operator_slots: 0\n"
                                "    idle_timeout_s: 0.2\n"));
  auto listening = connect(dir.socket());  // idle too, from now on
  ASSERT_TRUE(listening);
  // Every slot taken by connections that never send anything.
  RawConnection first(dir.socket());
  RawConnection second(dir.socket());
  for (RawConnection* idle : {&first, &second}) {
    const std::string told = idle->line();  // waits for the daemon to close it
    EXPECT_EQ(error_code_of(told), -32003) << told;
    EXPECT_NE(told.find("idle for 0.2 s (daemon.control.idle_timeout_s); closing"),
              std::string::npos)
        << told;
    EXPECT_TRUE(idle->closed_by_peer());
  }
  auto client = connect(dir.socket());
  ASSERT_TRUE(client);
  EXPECT_TRUE(client->call("stats").contains("result"));
  client->call("daemon.stop");
  const Outcome out = daemon.wait();
  EXPECT_EQ(out.exit_code, 0) << out.output;
  EXPECT_NE(out.output.find(fmt::format("control socket: closing the connection of uid {} pid {}: "
                                        "idle for 0.2 s",
                                        ::geteuid(), ::getpid())),
            std::string::npos)
      << out.output;
}

}  // namespace
