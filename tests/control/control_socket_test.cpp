// The control socket of a running jointd (mock backend, real time), from the outside: a parameter
// set mid-run changes the FAM from the tick it was acknowledged with; eight clients get every one
// of a thousand answers; stats and the report show the backend's counters; malformed input of
// every kind gets an error or a closed connection and the daemon runs on; a second daemon on the
// same socket is refused. Access: control_socket_access_test.cpp; restarts and tables:
// control_socket_restart_test.cpp; jointctl: control_socket_jointctl_test.cpp.
#include <gtest/gtest.h>

#include <fmt/format.h>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <optional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "control_socket_support.hpp"

namespace {

using namespace jointd::test;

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
  // The mock joints through the board protocol: the CAN host's counters. The test stops the
  // daemon itself (the duration only bounds a hung run), and counts ticks, not seconds: on a
  // loaded machine a real-time loop skips the periods it overran.
  Daemon daemon(dir, dir.config("", "hal: {backend: can_sim, can_sim: {inner: mock}}\n"),
                {"--duration", "60", "--report", report.string()});
  auto client = connect(dir.socket());
  ASSERT_TRUE(client);
  while (ticks(*client) < 125) std::this_thread::sleep_for(20ms);
  const Json stats = result_of(client->call("stats"));
  ASSERT_TRUE(stats.contains("backend")) << stats;
  // One exchange with the boards a tick.
  EXPECT_GE(stats["backend"]["exchanges"].get<std::uint64_t>(), stats["ticks"].get<std::uint64_t>())
      << stats;
  for (const char* key : {"late_replies", "duplicate_replies", "missing_readings", "safe_entries",
                          "recoveries", "latches", "arming_faults"}) {
    EXPECT_EQ(stats["backend"][key], 0) << key;
  }
  std::this_thread::sleep_for(100ms);  // a few more exchanges for the report than for `stats`
  EXPECT_EQ(result_of(client->call("daemon.stop"))["stopping"], true);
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

}  // namespace
