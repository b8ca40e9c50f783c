// libFuzzer target: request lines for the control socket (the JSON-RPC parser, the dispatcher and
// every daemon method) against the real control loop on the mock backend, ticked in-process
// while an answer waits for the RT side. Each input is one or more lines. Every line must be
// answered by exactly one well-formed JSON-RPC response (or by nothing, for notifications), and
// the daemon must keep running with its limits intact; anything else traps. The fuzzer is an
// operator (LocalDaemon's default), so every method is reached. A `daemon.stop` ends
// that daemon and the next input gets a fresh one.
#include <dlfcn.h>
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <string>
#include <string_view>

#include "local_daemon.hpp"

namespace {

using jointd::control::Json;

std::filesystem::path state_dir;
std::unique_ptr<jointd::test::LocalDaemon> local_daemon;

void start_daemon() {
  local_daemon.reset();
  local_daemon = std::make_unique<jointd::test::LocalDaemon>(
      std::filesystem::path(JOINTD_SOURCE_DIR) / "tests/control/configs/control_mock.yaml",
      JOINTD_FUZZ_PLUGIN_DIR, state_dir);
}

bool well_formed(const Json& message) {
  if (!message.is_object() || message.value("jsonrpc", "") != "2.0" || !message.contains("id")) {
    return false;
  }
  const Json& id = message["id"];
  if (!id.is_null() && !id.is_string() && !id.is_number()) return false;
  if (message.contains("result") == message.contains("error")) return false;
  if (message.contains("error")) {
    const Json& error = message["error"];
    return error.is_object() && error.contains("code") && error["code"].is_number_integer() &&
           error.contains("message") && error["message"].is_string();
  }
  return true;
}

bool well_formed_response(const std::string& line) {
  if (line.find('\n') != std::string::npos) return false;  // one message, one line
  const Json response = Json::parse(line, nullptr, false);
  if (response.is_discarded()) return false;
  if (!response.is_array()) return well_formed(response);
  if (response.empty()) return false;
  for (const Json& message : response) {
    if (!well_formed(message)) return false;
  }
  return true;
}

// A notification (JSON-RPC 2.0, section 4.1): an object with the version and a method, no id.
bool notification(std::string_view line) {
  const Json message = Json::parse(line, nullptr, false);
  return message.is_object() && !message.contains("id") && message.contains("jsonrpc") &&
         message["jsonrpc"] == "2.0" && message.contains("method") && message["method"].is_string();
}

// The config's limits, which no request may loosen.
void check_limits() {
  const auto& joints = local_daemon->loop().joints();
  if (joints[0].trajectory_stages[0]->params()[9] > 0.2) __builtin_trap();  // fam.max_correction
  if (joints[1].velocity_stage->params()[2] > 12) __builtin_trap();         // hip pi.output_limit
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  spdlog::set_level(spdlog::level::off);
  // Held open for good: a fresh daemon's loader then maps the very same plugins again, and
  // libFuzzer's coverage counters in them stay valid when the old daemon unloads its copies.
  for (const char* plugin : {"jointd_fam.so", "jointd_pi.so"}) {
    if (::dlopen((std::filesystem::path(JOINTD_FUZZ_PLUGIN_DIR) / plugin).c_str(), RTLD_NOW) ==
        nullptr) {
      std::fprintf(stderr, "%s\n", ::dlerror());
      return 1;
    }
  }
  const std::filesystem::path shm("/dev/shm");  // table saves fsync: cheap on tmpfs
  state_dir = (std::filesystem::exists(shm) ? shm : std::filesystem::temp_directory_path()) /
              ("jointd-control-fuzz-" + std::to_string(::getpid()));
  std::filesystem::create_directories(state_dir);
  std::atexit([] { std::filesystem::remove_all(state_dir); });
  start_daemon();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  std::string_view input(reinterpret_cast<const char*>(data), size);
  while (!input.empty()) {
    const std::size_t newline = input.find('\n');
    const std::string_view line = input.substr(0, newline);
    input.remove_prefix(newline == std::string_view::npos ? input.size() : newline + 1);
    if (line.empty()) continue;
    const std::string response = local_daemon->request(line);
    if (!response.empty() && !well_formed_response(response)) __builtin_trap();
    if (!response.empty() && notification(line)) __builtin_trap();  // answered, whatever its params
    check_limits();
  }
  if (local_daemon->loop().finished()) start_daemon();
  return 0;
}
