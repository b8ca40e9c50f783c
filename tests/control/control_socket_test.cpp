// The control socket of a running jointd (mock backend; real time unless a test says lockstep),
// from the outside: a parameter set mid-run changes the FAM from the tick it was acknowledged
// with; eight clients get every one of a thousand answers; malformed input of every kind gets an
// error or a closed connection and the daemon runs on; a peer that is not allowed is refused;
// learned tables survive a restart, and a kill -9 during a save never leaves a corrupt table;
// jointctl speaks the same protocol with its exit codes; a stage slow on purpose is counted over
// its budget, shown and logged at a bounded rate; after a kill -9 the next start waits,
// disarmed, until `jointctl arm` and `jointctl motion start`. Run as root, a second user (nobody)
// may read but not change, cannot fill the slots kept for operators, and every change is logged
// with the uid and pid that made it; idle connections are closed.
#include <grp.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <sys/wait.h>
#include <unistd.h>

#include <jointd/learned_state.hpp>
#include <jointd/persist/atomic_file.hpp>

#include <fmt/format.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "client.hpp"
#include "daemon_process.hpp"

namespace {

namespace fs = std::filesystem;
using Json = nlohmann::json;
using jointd::jointctl::Client;
using jointd::jointctl::Unreachable;
using namespace std::chrono_literals;

const fs::path kBaseConfig =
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

using jointd::test::Outcome;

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
std::unique_ptr<Client> connect(const fs::path& socket) {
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

const Json& result_of(const Json& response) {
  EXPECT_TRUE(response.contains("result")) << response;
  return response.contains("result") ? response["result"] : response;
}

std::uint64_t ticks(Client& client) {
  return result_of(client.call("stats"))["ticks"];
}

// Blocks until the loop has run `time_s` seconds.
void wait_for_time(Client& client, double time_s) {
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

int error_code_of(const std::string& line) {
  const Json message = Json::parse(line, nullptr, false);
  if (message.is_discarded() || !message.contains("error")) return 0;
  return message["error"]["code"].get<int>();
}

struct CsvRow {
  std::uint64_t tick = 0;
  double knee_correction = 0;
};

std::vector<CsvRow> knee_corrections(const fs::path& csv) {
  std::ifstream in(csv);
  std::string line;
  std::getline(in, line);  // time_s,phase,knee.desired_rad,knee.measured_rad,knee.error_rad,
                           // knee.correction_rad,...
  std::vector<CsvRow> rows;
  while (std::getline(in, line)) {
    std::stringstream fields(line);
    std::string field;
    std::vector<double> values;
    while (std::getline(fields, field, ',')) values.push_back(std::stod(field));
    if (values.size() < 6) continue;
    rows.push_back({static_cast<std::uint64_t>(std::llround(values[0] / 0.004)), values[5]});
  }
  return rows;
}

TEST(ControlSocket, AlphaSetMidRunChangesTheFamFromTheAcknowledgedTick) {
  TempDir dir;
  const fs::path csv = dir.path() / "telemetry.csv";
  // alpha 0: the table stays exactly zero, and so does the correction, until alpha is set. No
  // actuator delay, so a learned cell is visited again at once.
  const fs::path config = dir.config(
      "", "joints:\n  settings:\n    knee: {fam: {alpha: 0, actuator_delay_ticks: 0}}\n");
  Daemon daemon(dir, config, {"--telemetry", csv.string()});
  auto client = connect(dir.socket());
  ASSERT_TRUE(client);
  wait_for_time(*client, 1.2);  // in the first cycle, past the 0.5 s settling
  const Json set =
      client->call("params.set", {{"joints", "knee"}, {"param", "fam.alpha"}, {"value", 0.05}});
  const std::uint64_t acknowledged = result_of(set)["changes"][0]["tick"];
  wait_for_time(*client, 2.5);
  EXPECT_EQ(result_of(client->call("daemon.stop"))["stopping"], true);
  const Outcome out = daemon.wait();
  ASSERT_EQ(out.exit_code, 0) << out.output;

  const std::vector<CsvRow> rows = knee_corrections(csv);
  ASSERT_GT(rows.size(), 100u);
  std::optional<std::uint64_t> first_nonzero;
  for (const CsvRow& row : rows) {
    if (row.knee_correction == 0.0) continue;
    first_nonzero = row.tick;
    break;
  }
  ASSERT_TRUE(first_nonzero) << "the FAM never corrected after tick " << acknowledged;
  EXPECT_GE(*first_nonzero, acknowledged);
  // Learning starts at once; the bound is a cycle, as an overrunning loop skips ticks.
  EXPECT_LE(*first_nonzero, acknowledged + 500);
  std::printf("alpha acknowledged at tick %llu; first FAM correction at tick %llu\n",
              static_cast<unsigned long long>(acknowledged),
              static_cast<unsigned long long>(*first_nonzero));
}

TEST(ControlSocket, EightClientsSendingAThousandRequestsGetEveryAnswer) {
  TempDir dir;
  Daemon daemon(dir, dir.config());
  ASSERT_TRUE(connect(dir.socket()));
  constexpr int kClients = 8;
  constexpr int kPerClient = 125;
  std::atomic<int> answered{0};
  std::atomic<int> failed{0};
  // Round-trip times in microseconds: reads, and sets (which wait for the RT thread's tick).
  std::vector<std::vector<double>> reads(kClients);
  std::vector<std::vector<double>> sets(kClients);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> threads;
  for (int c = 0; c < kClients; ++c) {
    threads.emplace_back([&, c] {
      try {
        if (c == kClients - 1) {
          // One client sends all its requests before reading any answer.
          Client client(dir.socket(), 10000ms);
          for (int i = 0; i < kPerClient; ++i) {
            client.send_line(Json{{"jsonrpc", "2.0"}, {"id", i}, {"method", "stats"}}.dump());
          }
          for (int i = 0; i < kPerClient; ++i) {
            const Json message = Json::parse(*client.read_line(10000ms));
            if (message["id"] == i && message.contains("result"))
              ++answered;
            else
              ++failed;
          }
          return;
        }
        Client client(dir.socket(), 10000ms);
        for (int i = 0; i < kPerClient; ++i) {
          Json params;
          std::string method;
          switch (i % 5) {
            case 0:
              method = "stats";
              break;
            case 1:
              method = "params.get";
              params = {{"joints", "legs"}, {"param", "pi.kp"}};
              break;
            case 2:
              method = "joints.list";
              break;
            case 3:
              method = "params.set";
              params = {{"joints", "hip"}, {"param", "pi.ki"}, {"value", 100 + c}};
              break;
            default:
              method = "params.list";
              params = {{"joints", "knee"}};
              break;
          }
          const auto sent = std::chrono::steady_clock::now();
          const Json response = client.call(method, params);
          (method == "params.set" ? sets : reads)[c].push_back(
              std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - sent)
                  .count());
          if (response.contains("result"))
            ++answered;
          else
            ++failed;
        }
      } catch (const std::exception& e) {
        ADD_FAILURE() << "client " << c << ": " << e.what();
      }
    });
  }
  for (auto& t : threads) t.join();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  EXPECT_EQ(answered.load(), kClients * kPerClient);
  EXPECT_EQ(failed.load(), 0);

  const auto summary = [](const std::vector<std::vector<double>>& per_client) {
    std::vector<double> all;
    for (const auto& l : per_client) all.insert(all.end(), l.begin(), l.end());
    std::sort(all.begin(), all.end());
    if (all.empty()) return std::string("none");
    return fmt::format("p50 {:.0f} us, p99 {:.0f} us, max {:.0f} us ({})", all[all.size() / 2],
                       all[all.size() * 99 / 100], all.back(), all.size());
  };
  std::printf(
      "%d requests from %d clients in %.3f s (%.0f/s); round trips of reads: %s; of sets "
      "(answered after the RT tick that took them): %s\n",
      kClients * kPerClient, kClients, wall, kClients * kPerClient / wall, summary(reads).c_str(),
      summary(sets).c_str());
  auto client = connect(dir.socket());
  const Json stats = result_of(client->call("stats"));
  EXPECT_EQ(stats["control"]["clients"], 1);
  EXPECT_TRUE(stats["running"].get<bool>());
}

TEST(ControlSocket, StatsAndTheReportShowTheBackendsCounters) {
  TempDir dir;
  const fs::path report = dir.path() / "report.json";
  // The mock joints through the board protocol: the CAN host's counters.
  Daemon daemon(dir, dir.config("", "hal: {backend: can_sim, can_sim: {inner: mock}}\n"),
                {"--duration", "1.5", "--report", report.string()});
  auto client = connect(dir.socket());
  ASSERT_TRUE(client);
  wait_for_time(*client, 0.5);
  const Json stats = result_of(client->call("stats"));
  ASSERT_TRUE(stats.contains("backend")) << stats;
  EXPECT_GT(stats["backend"]["exchanges"].get<std::uint64_t>(), 100u);
  for (const char* key : {"late_replies", "duplicate_replies", "missing_readings", "safe_entries",
                          "recoveries", "latches", "arming_faults"}) {
    EXPECT_EQ(stats["backend"][key], 0) << key;
  }
  client.reset();
  const Outcome out = daemon.wait();
  ASSERT_EQ(out.exit_code, 0) << out.output;
  const Json run = Json::parse(std::ifstream(report));
  EXPECT_GT(run["backend"]["exchanges"].get<std::uint64_t>(),
            stats["backend"]["exchanges"].get<std::uint64_t>());
  EXPECT_EQ(run["backend"]["safe_entries"], 0);
}

TEST(ControlSocket, MalformedInputGetsAnErrorOrAClosedConnectionAndTheDaemonRunsOn) {
  TempDir dir;
  Daemon daemon(dir, dir.config("    max_clients: 8\n"));
  auto client = connect(dir.socket());
  ASSERT_TRUE(client);
  const std::uint64_t ticks_before = ticks(*client);

  {  // Errors on one connection, which stays usable.
    RawConnection raw(dir.socket());
    const std::vector<std::pair<std::string, int>> lines{
        {"this is not JSON", -32700},
        {std::string("{\"jsonrpc\":\"2.0\",\0\xff\xfe garbage", 32), -32700},
        {R"({"jsonrpc":"2.0","id":1,"method":"params.set","params":{"joints":5,"param":"kp","value":1}})",
         -32602},
        {R"({"jsonrpc":"2.0","id":2,"method":"params.set","params":{"joints":"knee","param":"fam.alpha","value":"x"}})",
         -32602},
        {R"({"jsonrpc":"2.0","id":3,"method":"no.such.method"})", -32601},
        {R"({"jsonrpc":"2.0","id":4,"method":"params.set","params":{"joints":"knee","param":"fam.alpha","value":1e300}})",
         -32602},
        {R"({"jsonrpc":"2.0","id":5,"method":"params.set","params":{"joints":"knee","param":"fam.max_correction","value":0.9}})",
         -32001},
        {R"({"jsonrpc":"2.0","id":6,"method":"stats","params":[1,2]})", -32602},
        {std::string(100, '[') + std::string(100, ']'), -32600},
        {R"({"jsonrpc":"2.0","id":{"a":1},"method":"stats"})", -32600},
        {"[]", -32600},
        // A number beyond a double's range: a parse error, not an internal one.
        {R"({"jsonrpc":"2.0","id":8,"method":"params.set","params":{"joints":"knee","param":"fam.alpha","value":1e400}})",
         -32700},
        // JSON true is no number.
        {R"({"jsonrpc":"2.0","id":9,"method":"params.set","params":{"joints":"knee","param":"fam.alpha","value":true}})",
         -32602},
    };
    for (const auto& [line, code] : lines) {
      ASSERT_TRUE(raw.send(line + "\n"));
      EXPECT_EQ(error_code_of(raw.line()), code) << line;
    }
    // Notifications, whatever their params, are not answered: the next answer is the stats'.
    ASSERT_TRUE(raw.send(R"({"jsonrpc":"2.0","method":"daemon.stop","params":[1]})"
                         "\n"
                         R"({"jsonrpc":"2.0","method":"params.set","params":"knee"})"
                         "\n"
                         R"({"jsonrpc":"2.0","id":7,"method":"stats"})"
                         "\n"));
    EXPECT_EQ(Json::parse(raw.line())["id"], 7);
  }
  {  // A 10 MB line: an error, then the connection is closed.
    RawConnection raw(dir.socket());
    const std::string huge(10 << 20, 'x');
    std::thread writer([&] { raw.send(huge + "\n"); });  // stops once the daemon closes
    const std::string answer = raw.line();
    writer.join();
    EXPECT_EQ(error_code_of(answer), -32600) << answer;
    EXPECT_NE(answer.find("longer than 65536 bytes"), std::string::npos) << answer;
    EXPECT_TRUE(raw.closed_by_peer());
  }
  for (const std::string& partial :
       {std::string(R"({"jsonrpc":"2.0","id":1,"meth)"),
        std::string(R"({"jsonrpc":"2.0","id":1,"method":"tables.reset"})"
                    "\n"),
        std::string(70000, '{')}) {
    RawConnection raw(dir.socket());  // hangs up mid-message, or without reading its answer
    raw.send(partial);
  }
  {  // More connections than max_clients: the extra ones are told and closed.
    std::vector<std::unique_ptr<RawConnection>> many;
    for (int i = 0; i < 7; ++i) many.push_back(std::make_unique<RawConnection>(dir.socket()));
    RawConnection one_too_many(dir.socket());
    EXPECT_EQ(error_code_of(one_too_many.line()), -32003);
  }

  // Still running, still serving, parameters as configured.
  std::this_thread::sleep_for(100ms);
  EXPECT_GT(ticks(*client), ticks_before);
  const Json alpha = client->call("params.get", {{"joints", "knee"}, {"param", "fam.alpha"}});
  EXPECT_EQ(result_of(alpha)["params"][0]["value"], 0.05);
  EXPECT_EQ(result_of(client->call(
                "params.get",
                {{"joints", "knee"}, {"param", "fam.max_correction"}}))["params"][0]["value"],
            0.2);
  client->call("daemon.stop");
  const Outcome out = daemon.wait();
  EXPECT_EQ(out.exit_code, 0) << out.output;
}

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

std::vector<double> table_cells(const fs::path& file) {
  const std::vector<std::byte> blob = jointd::persist::read_file(file);
  std::vector<double> cells((blob.size() - sizeof(jointd::learned::Header)) / sizeof(double));
  std::memcpy(cells.data(), blob.data() + sizeof(jointd::learned::Header),
              cells.size() * sizeof(double));
  return cells;
}

TEST(ControlSocket, RestartingTheDaemonRestoresTheLearnedTables) {
  TempDir dir;
  const auto run = [&](const std::string& rest, const char* duration) {
    const fs::path report = dir.path() / "report.json";
    Daemon daemon(dir, dir.config("", rest),
                  {"--lockstep", "--duration", duration, "--report", report.string()});
    const Outcome out = daemon.wait();
    EXPECT_EQ(out.exit_code, 0) << out.output;
    return std::make_pair(out.output, Json::parse(std::ifstream(report)));
  };
  // A FAM that helps on the mock plant: no actuator delay to compensate, a brisk rate.
  const auto [first_log, first] =
      run("joints:\n  settings:\n    knee: {fam: {alpha: 0.2, actuator_delay_ticks: 0}}\n",
          "20.5");  // learns for ten cycles, saves at the stop
  ASSERT_TRUE(fs::exists(dir.table())) << first_log;
  const std::vector<double> learned = table_cells(dir.table());

  // Learning off: what it starts with is what it saves at its stop.
  const auto [second_log, second] =
      run("joints:\n  settings:\n    knee: {fam: {alpha: 0, actuator_delay_ticks: 0}}\n", "4.5");
  EXPECT_NE(second_log.find("learned table loaded (warm start)"), std::string::npos) << second_log;
  EXPECT_EQ(table_cells(dir.table()), learned);
  // The restored table tracks from its first whole cycle (cycle 0 holds the settling) as the
  // learned run did at its end, not as a fresh start.
  const double fresh = first["joints"][0]["cycle_rms_deg"][1];
  const double learned_end = first["joints"][0]["cycle_rms_deg"].back();
  const double restored = second["joints"][0]["cycle_rms_deg"][1];
  EXPECT_LT(restored, 0.7 * fresh);
  std::printf(
      "knee RMS of cycle 1: %.3f deg fresh, %.3f deg restored (%.3f deg after ten cycles "
      "of learning)\n",
      fresh, restored, learned_end);
}

bool temp_file_in(const fs::path& dir) {
  std::error_code error;
  for (fs::directory_iterator it(dir, error); !error && it != fs::directory_iterator();
       it.increment(error)) {
    if (it->path().filename().string().starts_with(".knee.fam.table.tmp-")) return true;
  }
  return false;
}

TEST(ControlSocket, KillNineDuringASaveNeverLeavesACorruptTable) {
  TempDir dir;
  // A 368 kB table saved back to back.
  const fs::path config =
      dir.config("  save_period_s: 0.001\n",
                 "joints:\n  settings:\n    knee: {fam: {phase_sets: 360, error_sets: 128}}\n");
  const jointd::learned::Shape shape{{360, 128, 0, 0}, {1.0, 0.1, 0, 0}};
  std::mt19937 random(42);
  std::uniform_int_distribution<int> delay_ms(0, 100);
  int kills_mid_save = 0;
  constexpr int kKills = 12;
  for (int kill = 0; kill < kKills; ++kill) {
    Daemon daemon(dir, config);
    while (!fs::exists(dir.table())) std::this_thread::sleep_for(1ms);
    if (kill % 2 == 0) {
      // The moment a save's temporary file appears: between its creation and its rename.
      const auto give_up = std::chrono::steady_clock::now() + 5s;
      while (!temp_file_in(dir.table().parent_path()) &&
             std::chrono::steady_clock::now() < give_up) {
      }
    } else {
      std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms(random)));
    }
    daemon.signal(SIGKILL);
    EXPECT_EQ(daemon.wait().exit_code, 128 + SIGKILL);
    kills_mid_save += temp_file_in(dir.table().parent_path()) ? 1 : 0;

    const std::vector<std::byte> blob = jointd::persist::read_file(dir.table());
    std::vector<double> cells(shape.cell_count());
    std::uint64_t updates = 0;
    std::array<char, 256> why{};
    EXPECT_TRUE(jointd::learned::check_sealed(blob, why) &&
                jointd::learned::read_blob(blob, "fam", "knee", shape, cells, updates, why))
        << "after kill " << kill << ": " << why.data();
  }
  std::printf("%d of %d kills landed in the middle of a save\n", kills_mid_save, kKills);
  EXPECT_GT(kills_mid_save, 0);

  // The next start clears what the interrupted saves left and loads the table.
  Daemon daemon(dir, config, {"--lockstep", "--duration", "0.1"});
  const Outcome out = daemon.wait();
  EXPECT_EQ(out.exit_code, 0) << out.output;
  EXPECT_NE(out.output.find("learned table loaded (warm start)"), std::string::npos) << out.output;
  EXPECT_FALSE(temp_file_in(dir.table().parent_path()));
}

TEST(ControlSocket, ASecondDaemonOnTheSameSocketIsRefused) {
  TempDir dir;
  Daemon first(dir, dir.config());
  auto client = connect(dir.socket());
  ASSERT_TRUE(client);
  Daemon second(dir, dir.config(), {"--lockstep", "--duration", "1"});
  const Outcome out = second.wait();
  EXPECT_EQ(out.exit_code, 1);
  EXPECT_NE(out.output.find("another process is listening on " + dir.socket().string()),
            std::string::npos)
      << out.output;
  EXPECT_TRUE(client->call("stats").contains("result"));  // the first one is untouched
}

// `command`'s exit code and standard output.
Outcome run_shell(const std::string& command) {
  FILE* pipe = ::popen(command.c_str(), "r");
  std::string output;
  char buffer[4096];
  while (std::fgets(buffer, sizeof buffer, pipe) != nullptr) output += buffer;
  const int status = ::pclose(pipe);
  return Outcome{WIFEXITED(status) ? WEXITSTATUS(status) : -1, output};
}

Outcome jointctl(const fs::path& socket, const std::string& args) {
  return run_shell(std::string(JOINTCTL_BINARY) + " --socket " + socket.string() + " " + args +
                   " 2>&1");
}

TEST(ControlSocket, JointctlSpeaksTheProtocolWithItsExitCodes) {
  TempDir dir;
  Daemon daemon(dir, dir.config());
  ASSERT_TRUE(connect(dir.socket()));
  const fs::path s = dir.socket();
  const auto expect = [&](const std::string& args, int code, const std::string& words) {
    const Outcome out = jointctl(s, args);
    EXPECT_EQ(out.exit_code, code) << "jointctl " << args << "\n" << out.output;
    EXPECT_NE(out.output.find(words), std::string::npos) << "jointctl " << args << "\n"
                                                         << out.output;
    return out.output;
  };
  expect("joints", 0, "knee               dc_motor  board 0 ch 0  stack [fam, pi]  learning on");
  expect("get knee fam.alpha", 0, "knee fam.alpha = 0.05");
  expect("set knee fam.alpha 0.1", 0, "knee fam.alpha = 0.1 (was 0.05), in effect from tick");
  expect("set legs kp 15", 0, "hip pi.kp = 15 (was 20)");
  expect("set knee fam.alpha 50", 1, "fam.alpha: 50 is outside [0, 10]");
  expect("set knee fam.update_rule sometimes", 1, "is not one of every_active, weighted, max_only");
  expect("set knee fam.alpha", 2, "VALUE is required");
  expect("frobnicate", 2, "'frobnicate' is not a command; the commands:");
  expect("status", 2, "'status' is not a command (did you mean 'stats'?); the commands:");
  expect("daemon stop", 2, "  stop       controlled stop: ramp down, save tables, exit");
  expect("", 2, "a command is needed; the commands:");
  expect("get kne fam.alpha", 1, "no joint or group \"kne\" (did you mean 'knee'?)");
  expect("get knee fam.alhpa", 1, "(did you mean 'fam.alpha'?)");
  expect("learning knee frozen", 0, "knee learning frozen");
  expect("params hip", 0, "hip pi.output_limit = 12 V");
  expect("stats", 0, "board 1: online armed");
  expect("fam save", 0, "knee fam: done at tick");
  expect("tables save --motion crouch", 0, "knee fam: done at tick");
  expect("tables save --motion crouhc", 1, "(did you mean 'crouch'?)");
  EXPECT_TRUE(fs::exists(dir.table()));
  expect("fam load knee", 0, "knee fam: done at tick");
  expect("tables reset", 0, "knee fam: done at tick");
  // Piped: a header of the columns with their units, then a line per cycle.
  const std::string watched = expect("watch --cycles 1", 0,
                                     "motion cycle time_s drives margin_mm knee_deg hip_deg "
                                     "elbow_deg\ncrouch ");
  EXPECT_NE(watched.find(" armed - "), std::string::npos) << watched;
  expect("motion stop", 0, "motion stop requested");
  expect("call methods", 0, "\"params.set\"");
  expect("call stats '{\"x\": 1}'", 1, "unknown parameter \"x\"");
  expect("call stats 'not json'", 2, "PARAMS must be a JSON object");
  const Outcome json = jointctl(s, "--json stats");
  EXPECT_EQ(json.exit_code, 0);
  EXPECT_TRUE(Json::parse(json.output)["running"].get<bool>()) << json.output;
  EXPECT_EQ(jointctl(dir.path() / "nowhere.sock", "stats").exit_code, 3);
  expect("stop", 0, "jointd stops");
  EXPECT_EQ(daemon.wait().exit_code, 0);
  expect("stats", 3, "cannot connect");
}

// The entry of `name` in a stage_timing list (stages or controllers); null when there is none.
Json timed(const Json& list, const std::string& name) {
  for (const Json& entry : list) {
    if (entry["name"] == name) return entry;
  }
  return nullptr;
}

std::vector<std::string> lines_with(const std::string& text, const std::string& words) {
  std::vector<std::string> found;
  std::istringstream lines(text);
  for (std::string line; std::getline(lines, line);) {
    if (line.find(words) != line.npos) found.push_back(line);
  }
  return found;
}

// A stage slow on purpose: the test plugin `slow` in the hip's stack spins 300 us an update,
// against a controller budget of 100 us. stats, jointctl and the report show its figures, each
// of its ticks is counted over budget, and the log says so at most once every 5 s.
TEST(ControlSocket, ASlowStageIsCountedShownAndLoggedAtABoundedRate) {
  TempDir dir;
  const fs::path report = dir.path() / "report.json";
  const auto started = std::chrono::steady_clock::now();
  Daemon daemon(
      dir,
      dir.config("  stage_timing: {controller_us: 100}\n",
                 "joints: {settings: {hip: {stack: [slow, pi], slow: {busy_us: 300}}}}\n"),
      {"--plugin-dir", JOINTD_SLOW_PLUGIN_DIR, "--report", report.string()});
  auto client = connect(dir.socket());
  ASSERT_TRUE(client);
  wait_for_time(*client, 1.0);
  const Json stats = result_of(client->call("stats"));
  const Json slow = timed(stats["stage_timing"]["controllers"], "slow");
  ASSERT_FALSE(slow.is_null()) << stats["stage_timing"];
  EXPECT_EQ(slow["rate"], "trajectory");
  EXPECT_EQ(slow["instances"], 1);
  EXPECT_EQ(slow["budget_us"], 100.0);
  EXPECT_GT(slow["samples"].get<std::uint64_t>(), 40u);
  EXPECT_EQ(slow["over_budget"], slow["samples"]);
  EXPECT_GE(slow["p50_us"].get<double>(), 300.0 * 15 / 16) << "truncated to its bucket";
  const Json pi = timed(stats["stage_timing"]["controllers"], "pi");
  ASSERT_FALSE(pi.is_null());
  EXPECT_EQ(pi["instances"], 2);
  const Json tick = timed(stats["stage_timing"]["stages"], "tick");
  EXPECT_GE(tick["max_us"].get<double>(), 300.0) << "the slow stage is in its ticks";
  const Outcome shown = jointctl(dir.socket(), "stats");
  EXPECT_NE(shown.output.find("slow (1 x, trajectory rate)"), std::string::npos) << shown.output;
  EXPECT_NE(shown.output.find("  tick "), std::string::npos) << shown.output;

  // Past the first 5 s of serving: a warning is due.
  wait_for_time(*client, 6.5);
  client.reset();
  daemon.signal(SIGTERM);
  const Outcome out = daemon.wait();
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  ASSERT_EQ(out.exit_code, 0) << out.output;
  const std::vector<std::string> warnings =
      lines_with(out.output, "stages over budget in the last");
  EXPECT_GE(warnings.size(), 1u) << out.output;
  EXPECT_LE(static_cast<double>(warnings.size()), wall_s / 5) << out.output;
  for (const std::string& line : warnings) {
    EXPECT_NE(line.find(" slow "), std::string::npos) << line;
    EXPECT_NE(line.find("(budget 100 us, longest "), std::string::npos) << line;
  }

  const Json run = Json::parse(std::ifstream(report));
  const Json reported = timed(run["stage_timing"]["controllers"], "slow");
  ASSERT_FALSE(reported.is_null()) << run["stage_timing"];
  EXPECT_EQ(reported["over_budget"], reported["samples"]);
  EXPECT_EQ(reported["samples"], timed(run["stage_timing"]["stages"], "trajectory")["samples"])
      << "the hip's slow stage ran in every trajectory tick";
  EXPECT_GT(reported["samples"].get<std::uint64_t>(), slow["samples"].get<std::uint64_t>());
  EXPECT_EQ(timed(run["stage_timing"]["stages"], "read")["samples"], run["ticks"]);
}

// The output of a shell command (its standard error too).
std::string shell(const std::string& command) {
  return run_shell(command + " 2>&1").output;
}

// `jointctl watch` on a real terminal, tmux's 100 columns: the table is drawn over itself each
// cycle (one on the screen after two cycles), every line within the 100 columns.
TEST(ControlSocket, JointctlWatchRedrawsItsTableInPlaceOnATerminal) {
  TempDir dir;
  Daemon daemon(dir, dir.config());
  ASSERT_TRUE(connect(dir.socket()));
  const std::string session = "jointd-watch-" + std::to_string(::getpid());
  const std::string socket_option = "-L " + session;  // a tmux server of the test's own
  shell("tmux " + socket_option + " new-session -d -s watch -x 100 -y 30 '" + JOINTCTL_BINARY +
        " --socket " + dir.socket().string() + " watch --cycles 2; echo watched; sleep 60'");
  std::string screen;
  const auto give_up = std::chrono::steady_clock::now() + 20s;
  while (screen.find("watched") == std::string::npos &&
         std::chrono::steady_clock::now() < give_up) {
    std::this_thread::sleep_for(200ms);
    screen = shell("tmux " + socket_option + " capture-pane -p -t watch");
  }
  shell("tmux " + socket_option + " kill-server");
  ASSERT_NE(screen.find("watched"), std::string::npos) << screen;
  std::size_t tables = 0;
  for (std::size_t at = 0; (at = screen.find("motion crouch  cycle ", at)) != std::string::npos;
       ++at) {
    ++tables;
  }
  EXPECT_EQ(tables, 1u) << "redrawn in place:\n" << screen;
  EXPECT_NE(screen.find("drives armed  balance margin - mm"), std::string::npos) << screen;
  EXPECT_NE(screen.find("RMS tracking error of the cycle per joint [deg]"), std::string::npos);
  EXPECT_NE(screen.find("  knee"), std::string::npos) << screen;
  std::istringstream lines(screen);
  for (std::string line; std::getline(lines, line);) EXPECT_LE(line.size(), 100u) << line;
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

TEST(ControlSocket, AfterAKillNineTheNextStartWaitsForJointctlArmAndMotionStart) {
  TempDir dir;
  const fs::path marker = dir.state() / "jointd.running";
  {
    Daemon crashed(dir, dir.config());
    auto client = connect(dir.socket());
    ASSERT_TRUE(client);
    // Answered once the loop runs (the socket listens earlier, before the drives arm).
    EXPECT_EQ(result_of(client->call("stats"))["drives"], "armed") << "motion.start auto";
    EXPECT_TRUE(fs::exists(marker)) << "written at start";
    crashed.signal(SIGKILL);
    EXPECT_EQ(crashed.wait().exit_code, 128 + SIGKILL);
  }
  EXPECT_TRUE(fs::exists(marker)) << "nothing removed it";

  Daemon daemon(dir, dir.config());
  auto client = connect(dir.socket());
  ASSERT_TRUE(client);
  const fs::path s = dir.socket();
  const auto expect = [&](const std::string& args, int code, const std::string& words) {
    const Outcome out = jointctl(s, args);
    EXPECT_EQ(out.exit_code, code) << "jointctl " << args << "\n" << out.output;
    EXPECT_NE(out.output.find(words), std::string::npos) << "jointctl " << args << "\n"
                                                         << out.output;
  };
  wait_for_time(*client, 1.0);  // longer than the motion's 0.5 s settle
  Json stats = result_of(client->call("stats"));
  EXPECT_EQ(stats["drives"], "disarmed");
  EXPECT_TRUE(stats["motion_waiting"].get<bool>());
  EXPECT_FALSE(stats["motion_running"].get<bool>());
  expect("stats", 0, "drives disarmed  motion waiting");
  expect("motion start", 1, "the drives are disarmed: arm them first");
  expect("arm", 0, "drives armed; the motion waits for `jointctl motion start`");
  expect("motion start", 0, "motion start requested");
  stats = stats_when(*client, [](const Json& st) { return st["motion_running"].get<bool>(); });
  EXPECT_TRUE(stats["motion_running"].get<bool>()) << stats;
  expect("disarm", 0, "drives disarmed; the motion waits");
  stats = result_of(client->call("stats"));
  EXPECT_EQ(stats["drives"], "disarmed");
  EXPECT_TRUE(stats["motion_waiting"].get<bool>());
  daemon.signal(SIGTERM);
  EXPECT_EQ(daemon.wait().exit_code, 0);
  EXPECT_FALSE(fs::exists(marker)) << "an orderly stop removes it";
}

}  // namespace
