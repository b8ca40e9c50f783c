// jointctl: the operator's command line over jointd's control socket (docs/control-socket.md).
// Exit codes: 0 done, 1 the daemon refused the request, 2 a usage mistake, 3 daemon unreachable.
#include <fmt/format.h>
#include <CLI/CLI.hpp>

#include <unistd.h>
#include <cerrno>

#include <csignal>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iostream>
#include <optional>
#include <string>
#include <vector>

#include "client.hpp"
#include "command_words.hpp"
#include "cycle_view.hpp"
#include "setpoints.hpp"

namespace {

using Json = nlohmann::json;
using jointd::jointctl::Client;
using jointd::jointctl::Unreachable;

enum Exit : int { kOk = 0, kRejected = 1, kUsage = 2, kUnreachable = 3 };

struct Options {
  std::string socket;
  bool json = false;
  double timeout_s = 5;
};

// A joint selection as the daemon takes it: one name (joint, group or "all") or a list.
Json selection(const std::vector<std::string>& names) {
  if (names.empty()) return "all";
  if (names.size() == 1) return names.front();
  return names;
}

std::string number(double value) {
  return fmt::format("{:g}", value);
}

void print_joints(const Json& result) {
  for (const Json& j : result["joints"]) {
    std::string stack;
    for (const Json& c : j["stack"]) stack += (stack.empty() ? "" : ", ") + c.get<std::string>();
    fmt::print("{:<18} {:<9} board {} ch {}  stack [{}]{}\n", j["name"].get<std::string>(),
               j["actuator"].get<std::string>(), j["board"].get<int>(), j["channel"].get<int>(),
               stack,
               j.contains("learning") ? "  learning " + j["learning"].get<std::string>() : "");
  }
  for (const auto& [name, members] : result["groups"].items()) {
    std::string list;
    for (const Json& m : members) list += (list.empty() ? "" : ", ") + m.get<std::string>();
    fmt::print("group {}: {}\n", name, list);
  }
}

void print_params(const Json& result) {
  for (const Json& p : result["params"]) {
    std::string line = fmt::format("{} {}.{} = {}", p["joint"].get<std::string>(),
                                   p["controller"].get<std::string>(),
                                   p["param"].get<std::string>(), p["text"].get<std::string>());
    if (p.contains("unit") && !p["unit"].get<std::string>().empty()) {
      line += " " + p["unit"].get<std::string>();
    }
    if (p["configured"] != p["value"]) line += " (configured " + number(p["configured"]) + ")";
    if (p.contains("doc")) {
      line += fmt::format("  [{}, {}]{}{}  {}", number(p["min"]), number(p["max"]),
                          p["runtime"].get<bool>() ? "" : " fixed",
                          p["limit"].get<bool>() ? " limit" : "", p["doc"].get<std::string>());
    }
    fmt::print("{}\n", line);
  }
}

void print_changes(const Json& result) {
  for (const Json& c : result["changes"]) {
    fmt::print("{} {}.{} = {} (was {}), in effect from tick {} ({:.3f} s)\n",
               c["joint"].get<std::string>(), c["controller"].get<std::string>(),
               c["param"].get<std::string>(), c["text"].get<std::string>(),
               c["previous_text"].get<std::string>(), c["tick"].get<std::uint64_t>(),
               c["time_s"].get<double>());
  }
}

// "running", "held" (stopped at its rest posture) or "waiting" (for drives.arm, motion.start).
std::string motion_state(const Json& result) {
  if (result.value("motion_waiting", false)) return "waiting";
  return result["motion_running"].get<bool>() ? "running" : "held";
}

// Where the ticks' time goes: each stage that ran, each controller plugin and under it each of
// its instances (by joint), in us.
void print_stage_timing(const Json& timing) {
  if (!timing.value("enabled", false)) {
    fmt::print("stage timing off (daemon.stage_timing.enabled)\n");
    return;
  }
  fmt::print("  {:<24} {:>9} {:>9} {:>9} {:>9} {:>11}\n", "stage [us]", "p50", "p99", "max",
             "budget", "over budget");
  const auto row = [](const std::string& name, const Json& f) {
    const double budget = f["budget_us"].get<double>();
    fmt::print("  {:<24} {:>9.2f} {:>9.2f} {:>9.2f} {:>9} {:>11}\n", name,
               f["p50_us"].get<double>(), f["p99_us"].get<double>(), f["max_us"].get<double>(),
               budget > 0 ? number(budget) : "-", f["over_budget"].get<std::uint64_t>());
  };
  for (const Json& stage : timing["stages"]) {
    if (stage["samples"].get<std::uint64_t>() > 0) row(stage["name"].get<std::string>(), stage);
  }
  for (const Json& c : timing["controllers"]) {
    row(fmt::format("{} ({} x, {} rate)", c["name"].get<std::string>(),
                    c["instances"].get<std::uint64_t>(), c["rate"].get<std::string>()),
        c);
    for (const Json& instance : c.value("joints", Json::array())) {
      row("  " + instance["joint"].get<std::string>(), instance);
    }
  }
}

void print_stats(const Json& s) {
  fmt::print("ticks {}  time {:.1f} s  {}  drives {}  motion {}\n", s["ticks"].get<std::uint64_t>(),
             s["time_s"].get<double>(), s["running"].get<bool>() ? "running" : "stopped",
             s["drives"].get<std::string>(), motion_state(s));
  if (s["non_finite_faults"].get<std::uint64_t>() > 0) {
    fmt::print("non-finite faults {} (joints commanded zero for a value that was not a number)\n",
               s["non_finite_faults"].get<std::uint64_t>());
  }
  const Json& l = s["latency_us"];
  fmt::print(
      "overruns {}  missed periods {}  wake-up latency p50 {} us, p99 {} us, max {} us "
      "({} samples)\n",
      s["overruns"].get<std::uint64_t>(), s["missed_periods"].get<std::uint64_t>(),
      number(l["p50"]), number(l["p99"]), number(l["max"]), l["samples"].get<std::uint64_t>());
  if (s.contains("stage_timing")) print_stage_timing(s["stage_timing"]);
  const Json& sup = s["supervisor"];
  fmt::print("supervisor: {} checkpoints, {} roll-backs, {} guard trips\n",
             sup["checkpoints"].get<std::uint64_t>(), sup["rollbacks"].get<std::uint64_t>(),
             sup["guard_trips"].get<std::uint64_t>());
  for (const Json& j : s["joints"]) {
    fmt::print(
        "  {:<18} last cycle RMS {:8.4f} deg{}\n", j["name"].get<std::string>(),
        j["last_cycle_rms_deg"].get<double>(),
        j.contains("learning")
            ? fmt::format("  learning {}{}", j["learning"].get<std::string>(),
                          j["frozen_by_supervisor"].get<bool>() ? " (frozen by supervisor)" : "")
            : "");
  }
  for (const Json& b : s["boards"]) {
    fmt::print("  board {}: {} {} faults 0x{:x} stale {} ticks, {} frames lost\n",
               b["board"].get<int>(), b["online"].get<bool>() ? "online" : "OFFLINE",
               b["armed"].get<bool>() ? "armed" : "disarmed", b["fault_bits"].get<std::uint32_t>(),
               b["stale_ticks"].get<std::uint64_t>(), b["frames_lost"].get<std::uint64_t>());
  }
}

void print_tables(const Json& result) {
  for (const Json& t : result["tables"]) {
    fmt::print("{} {}: done at tick {}{}\n", t["joint"].get<std::string>(),
               t["controller"].get<std::string>(), t["tick"].get<std::uint64_t>(),
               t.contains("file") ? "  " + t["file"].get<std::string>() : "");
  }
}

void print_learning(const Json& result) {
  for (const Json& j : result["joints"]) {
    fmt::print("{} learning {}\n", j["joint"].get<std::string>(), j["mode"].get<std::string>());
  }
}

void print_motion(const Json& result) {
  fmt::print(
      "motion {} requested{} (motion {} now){}\n", result["requested"].get<std::string>(),
      result.contains("motion") ? ": " + result["motion"].get<std::string>() : "",
      motion_state(result),
      result.contains("cancelled")
          ? "; the pending start of " + result["cancelled"].get<std::string>() + " is cancelled"
          : "");
}

void print_motions(const Json& result) {
  const std::string current = result["current"].get<std::string>();
  for (const Json& name : result["motions"]) {
    const std::string n = name.get<std::string>();
    fmt::print("{} {}{}\n", n == current ? "*" : " ", n,
               n == result["default"].get<std::string>() ? " (default)" : "");
  }
  fmt::print("motion {}\n", motion_state(result));
}

void print_drives(const Json& result) {
  fmt::print(
      "drives {}{}\n", result["drives"].get<std::string>(),
      result["motion_waiting"].get<bool>() ? "; the motion waits for `jointctl motion start`" : "");
}

void print_stopping(const Json&) {
  fmt::print("jointd stops: commands ramp to zero, tables are saved\n");
}

// Runs one request; prints its result with `print` (or as JSON). Returns the exit code.
int run(const Options& options, const std::string& method, const Json& params,
        void (*print)(const Json&)) {
  Client client(options.socket, std::chrono::milliseconds(std::llround(options.timeout_s * 1000)));
  const Json response = client.call(method, params);
  if (response.contains("error")) {
    const Json& e = response["error"];
    if (options.json) {
      fmt::print("{}\n", e.dump());
    } else {
      fmt::print(stderr, "jointctl: {} (error {})\n", e.value("message", std::string("?")),
                 e.value("code", 0));
    }
    return kRejected;
  }
  const Json& result = response["result"];
  if (options.json || print == nullptr) {
    fmt::print("{}\n", result.dump(2));
  } else {
    print(result);
  }
  return kOk;
}

int watch(const Options& options, std::size_t cycles) {
  Client client(options.socket, std::chrono::milliseconds(std::llround(options.timeout_s * 1000)));
  const Json joints = client.call("joints.list");
  std::vector<std::string> names;  // the HAL's order: legs, spine, arms
  if (joints.contains("result")) {
    for (const Json& joint : joints["result"]["joints"])
      names.push_back(joint["name"].get<std::string>());
  }
  jointd::jointctl::CycleView view(std::move(names), ::isatty(STDOUT_FILENO) == 1);
  const Json response = client.call("subscribe", Json{{"stream", "cycles"}});
  if (response.contains("error")) {
    fmt::print(stderr, "jointctl: {}\n", response["error"].value("message", std::string("?")));
    return kRejected;
  }
  for (std::size_t seen = 0; cycles == 0 || seen < cycles;) {
    const std::optional<std::string> line = client.read_line(std::nullopt);
    if (!line) {
      fmt::print(stderr, "jointctl: jointd closed the connection\n");
      return kUnreachable;
    }
    const Json message = Json::parse(*line, nullptr, false);
    if (message.contains("error") && message["error"].is_object()) {  // e.g. closed when idle
      fmt::print(stderr, "jointctl: {}\n", message["error"].value("message", std::string("?")));
      return kUnreachable;
    }
    if (message.value("method", std::string()) != "cycle") continue;
    fmt::print("{}",
               options.json ? message["params"].dump() + "\n" : view.render(message["params"]));
    std::fflush(stdout);
    ++seen;
  }
  return kOk;
}

void print_stream(const Json& result) {
  if (result.contains("stopped")) {
    fmt::print("set-point stream {} {}: {} messages, {} refused, {} holds\n",
               result["session"].get<std::uint64_t>(),
               result["stopped"].get<bool>() ? "stopped" : "was not on",
               result["messages"].get<std::uint64_t>(), result["refused"].get<std::uint64_t>(),
               result["holds"].get<std::uint64_t>());
    return;
  }
  fmt::print(
      "set-point stream {} started: the joints hold where they are commanded until "
      "`jointctl setpoints send` moves them (a line every {} s at most)\n",
      result["session"].get<std::uint64_t>(), number(result["period_s"]));
}

// `jointctl setpoints send FILE` (or `-`, stdin): exit 1 when the daemon refused any line.
int send_setpoints(const Options& options, const std::string& from, double period_s) {
  Client client(options.socket, std::chrono::milliseconds(std::llround(options.timeout_s * 1000)));
  std::ifstream file;
  if (from != "-") {
    file.open(from);
    if (!file) {
      fmt::print(stderr, "jointctl: cannot read {}: {}\n", from, std::strerror(errno));
      return kUsage;
    }
  }
  const jointd::jointctl::StreamOutcome outcome =
      jointd::jointctl::send_setpoints(client, from == "-" ? std::cin : file,
                                       std::chrono::nanoseconds(std::llround(period_s * 1e9)));
  fmt::print("{} set-points sent, {} refused{}\n", outcome.sent, outcome.refused,
             outcome.refused > 0 ? " (first: " + outcome.first_refusal + ")" : "");
  return outcome.refused > 0 ? kRejected : kOk;
}

// The command line's words: each subcommand, and what they take.
struct Command {
  std::vector<std::string> joints;
  std::string joint;
  std::string param;
  std::string value;
  std::string action;
  std::string mode;
  std::string method;
  std::string raw_params;
  std::string table_motion;
  std::string motion_name;
  std::string setpoints_from = "-";
  double setpoints_period_s = 0.02;
  std::size_t cycles = 0;
  CLI::App* joints_cmd = nullptr;
  CLI::App* params_cmd = nullptr;
  CLI::App* get_cmd = nullptr;
  CLI::App* set_cmd = nullptr;
  CLI::App* learning_cmd = nullptr;
  CLI::App* stats_cmd = nullptr;
  CLI::App* fam_cmd = nullptr;
  CLI::App* tables_cmd = nullptr;
  CLI::App* watch_cmd = nullptr;
  CLI::App* motion_cmd = nullptr;
  CLI::App* arm_cmd = nullptr;
  CLI::App* disarm_cmd = nullptr;
  CLI::App* stop_cmd = nullptr;
  CLI::App* setpoints_cmd = nullptr;
  CLI::App* call_cmd = nullptr;
};

void declare_options(CLI::App& cli, Options& options) {
  const char* env_socket = std::getenv("JOINTD_SOCKET");
  options.socket = env_socket != nullptr ? env_socket : "/run/jointd/control.sock";
  cli.add_option("-s,--socket", options.socket, "the control socket ($JOINTD_SOCKET)")
      ->capture_default_str();
  cli.add_flag("--json", options.json, "print the daemon's JSON result");
  cli.add_option("--timeout", options.timeout_s, "seconds to wait for an answer")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
}

// The commands of the joints and their controllers: parameters, learning, tables, stats.
void declare_joint_commands(CLI::App& cli, Command& c) {
  c.joints_cmd = cli.add_subcommand("joints", "list the joints, their stacks and groups");
  c.params_cmd = cli.add_subcommand("params", "every parameter of the joints' controllers");
  c.params_cmd->add_option("JOINTS", c.joints, "joints or groups (default: all)");
  c.get_cmd = cli.add_subcommand("get", "read a parameter, e.g. get knees fam.alpha");
  c.get_cmd->add_option("JOINT", c.joint, "a joint, a group or all")->required();
  c.get_cmd->add_option("PARAM", c.param, "CONTROLLER.PARAM or PARAM")->required();
  c.set_cmd = cli.add_subcommand("set", "set a runtime parameter, e.g. set knee fam.alpha 0.1");
  c.set_cmd->add_option("JOINT", c.joint, "a joint, a group or all")->required();
  c.set_cmd->add_option("PARAM", c.param, "CONTROLLER.PARAM or PARAM")->required();
  c.set_cmd->add_option("VALUE", c.value, "a number, true/false or a choice name")->required();
  c.learning_cmd =
      cli.add_subcommand("learning", "switch learning: on, frozen (keep the table) or off");
  c.learning_cmd->add_option("JOINT", c.joint, "a joint, a group or all")->required();
  c.learning_cmd->add_option("MODE", c.mode, "on, frozen or off")
      ->required()
      ->check(CLI::IsMember({"on", "frozen", "off"}));
  c.stats_cmd = cli.add_subcommand("stats", "loop, latency, per-joint RMS, learning, boards");
  const auto add_table_command = [&](const char* name, const char* what) {
    auto* cmd = cli.add_subcommand(name, what);
    cmd->add_option("ACTION", c.action, "save, load or reset")
        ->required()
        ->check(CLI::IsMember({"save", "load", "reset"}));
    cmd->add_option("JOINTS", c.joints, "joints or groups (default: all)");
    cmd->add_option("--motion", c.table_motion,
                    "the tables of this motion (motion list; default: the one that runs)");
    return cmd;
  };
  c.fam_cmd = add_table_command("fam", "save, load or reset the FAM tables");
  c.tables_cmd = add_table_command("tables", "save, load or reset every learner's table");
}

// The commands of the robot as a whole: the cycles watched, the motion, the drives, the daemon,
// streamed set-points, and any method.
void declare_robot_commands(CLI::App& cli, Command& c) {
  c.watch_cmd = cli.add_subcommand("watch", "print each motion cycle's RMS per joint");
  c.watch_cmd->add_option("--cycles", c.cycles, "stop after this many cycles (0 = never)");
  c.motion_cmd =
      cli.add_subcommand("motion", "list the motions, start one (the default without NAME), stop");
  c.motion_cmd->add_option("ACTION", c.action, "list, start or stop")
      ->required()
      ->check(CLI::IsMember({"list", "start", "stop"}));
  c.motion_cmd->add_option("NAME", c.motion_name, "the motion to start (motion list)");
  c.arm_cmd = cli.add_subcommand("arm", "arm the drives; the joints hold where they are");
  c.disarm_cmd = cli.add_subcommand("disarm", "disarm the drives at once; the motion waits");
  c.stop_cmd = cli.add_subcommand("stop", "controlled stop: ramp down, save tables, exit");
  c.setpoints_cmd = cli.add_subcommand(
      "setpoints",
      "stream set-points: start, send FILE (or - for stdin, a JSON object a line), stop");
  c.setpoints_cmd->add_option("ACTION", c.action, "start, send or stop")
      ->required()
      ->check(CLI::IsMember({"start", "send", "stop"}));
  c.setpoints_cmd->add_option("FILE", c.setpoints_from, "send: the set-points, - for stdin");
  c.setpoints_cmd->add_option("--period", c.setpoints_period_s, "send: seconds between two lines")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  c.call_cmd = cli.add_subcommand("call", "send any method, e.g. call methods");
  c.call_cmd->add_option("METHOD", c.method, "the method")->required();
  c.call_cmd->add_option("PARAMS", c.raw_params, "its params as a JSON object");
}

// `call METHOD [PARAMS]`.
int call_method(const Options& options, const Command& c) {
  Json params;
  if (!c.raw_params.empty()) {
    params = Json::parse(c.raw_params, nullptr, false);
    if (params.is_discarded() || !params.is_object()) {
      fmt::print(stderr,
                 "jointctl: PARAMS must be a JSON object, e.g. '{{\"joints\": "
                 "\"knee\"}}'\n");
      return kUsage;
    }
  }
  return run(options, c.method, params, nullptr);
}

// The parsed command, run. Throws Unreachable, Json::exception.
int run_command(const Options& options, const Command& c) {
  if (*c.joints_cmd) return run(options, "joints.list", nullptr, print_joints);
  if (*c.params_cmd)
    return run(options, "params.list", Json{{"joints", selection(c.joints)}}, print_params);
  if (*c.get_cmd) {
    return run(options, "params.get", Json{{"joints", c.joint}, {"param", c.param}}, print_params);
  }
  if (*c.set_cmd) {
    return run(options, "params.set",
               Json{{"joints", c.joint}, {"param", c.param}, {"value", c.value}}, print_changes);
  }
  if (*c.learning_cmd) {
    return run(options, "learning.set", Json{{"joints", c.joint}, {"mode", c.mode}},
               print_learning);
  }
  if (*c.stats_cmd) return run(options, "stats", nullptr, print_stats);
  if (*c.fam_cmd || *c.tables_cmd) {
    Json params{{"joints", selection(c.joints)}};
    if (*c.fam_cmd) params["controller"] = "fam";
    if (!c.table_motion.empty()) params["motion"] = c.table_motion;
    return run(options, "tables." + c.action, params, print_tables);
  }
  if (*c.watch_cmd) return watch(options, c.cycles);
  if (*c.motion_cmd) {
    if (c.action == "list") return run(options, "motion.list", nullptr, print_motions);
    const Json params = c.action == "start" && !c.motion_name.empty()
                            ? Json{{"name", c.motion_name}}
                            : Json(nullptr);
    return run(options, "motion." + c.action, params, print_motion);
  }
  if (*c.arm_cmd) return run(options, "drives.arm", nullptr, print_drives);
  if (*c.disarm_cmd) return run(options, "drives.disarm", nullptr, print_drives);
  if (*c.stop_cmd) return run(options, "daemon.stop", nullptr, print_stopping);
  if (*c.setpoints_cmd) {
    if (c.action == "send") return send_setpoints(options, c.setpoints_from, c.setpoints_period_s);
    return run(options, "setpoints." + c.action, nullptr, print_stream);
  }
  if (*c.call_cmd) return call_method(options, c);
  return kUsage;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App cli{"jointctl: inspect and tune a running jointd over its control socket"};
  cli.require_subcommand(1);
  Options options;
  declare_options(cli, options);
  Command command;
  declare_joint_commands(cli, command);
  declare_robot_commands(cli, command);
  try {
    cli.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    if (const auto unknown = jointd::jointctl::unknown_command(cli, argc, argv)) {
      fmt::print(stderr, "{}", *unknown);
      return kUsage;
    }
    if (cli.get_subcommands().empty() && e.get_exit_code() != 0) {
      fmt::print(stderr, "jointctl: a command is needed; {}", jointd::jointctl::command_list(cli));
      return kUsage;
    }
    return cli.exit(e) == 0 ? kOk : kUsage;
  }
  try {
    return run_command(options, command);
  } catch (const Unreachable& e) {
    fmt::print(stderr, "jointctl: {}\n", e.what());
    return kUnreachable;
  } catch (const Json::exception& e) {
    fmt::print(stderr, "jointctl: unexpected answer from jointd: {}\n", e.what());
    return kUnreachable;
  }
}
