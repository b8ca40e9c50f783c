// Prints the control socket's method table as Markdown, from what the dispatcher serves: the
// daemon's methods (service::DaemonService::add_methods, as jointd registers them) on the control
// tests' mock robot, asked with the `methods` method itself. docs/control-socket.md holds it
// between its method-reference markers; ctest method_reference_docs fails when the two differ.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "control_mock.hpp"
#include "local_daemon.hpp"

namespace {

// A table cell: its pipes escaped, empty as a dash.
std::string cell(const std::string& text) {
  if (text.empty()) return "—";
  std::string escaped;
  for (const char c : text) escaped += c == '|' ? std::string("\\|") : std::string(1, c);
  return escaped;
}

}  // namespace

int main() {
  spdlog::set_level(spdlog::level::off);  // the loop's start-up lines are not the table's
  const std::filesystem::path state = std::filesystem::temp_directory_path() /
                                      ("jointd-describe-methods-" + std::to_string(::getpid()));
  int status = 0;
  try {
    jointd::test::LocalDaemon daemon(jointd::test::kConfig, JOINTD_PLUGIN_BUILD_DIR, state);
    const jointd::control::Json methods = daemon.call("methods").at("result").at("methods");
    std::printf("| method | params | who may call it | what it does |\n|---|---|---|---|\n");
    for (const jointd::control::Json& m : methods) {
      std::printf("| `%s` | %s | %s | %s |\n", m.at("method").get<std::string>().c_str(),
                  cell(m.at("params").get<std::string>()).c_str(),
                  m.at("access").get<std::string>().c_str(),
                  cell(m.at("summary").get<std::string>()).c_str());
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "describe_methods: %s\n", e.what());
    status = 1;
  }
  std::filesystem::remove_all(state);
  return status;
}
