// jointd: the joint-control daemon. `jointd --config FILE` runs until SIGTERM; with --lockstep
// and --duration it runs a simulated experiment to completion (CI, docs/reproducing.md).
// `jointd --describe-config` prints the configuration reference (docs/configuration.md),
// `jointd --describe` every loadable plugin's parameter declarations as JSON (jointd-tune), and
// `jointd --plugin-reference DIR` those of DIR's plugins as Markdown (docs/configuration.md).
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <span>

#include "app/config_reference.hpp"
#include "app/daemon_app.hpp"
#include "app/journal_sink.hpp"
#include "backends.hpp"
#include "loader/describe.hpp"

namespace {

// Under systemd (JOURNAL_STREAM is set) log to the journal with its priorities and fields,
// else to stderr.
void set_up_logging(const std::string& level) {
  std::shared_ptr<spdlog::logger> logger;
  if (std::getenv("JOURNAL_STREAM") != nullptr) {
    logger = std::make_shared<spdlog::logger>("jointd", jointd::app::make_journal_sink());
  } else {
    logger = spdlog::stderr_color_mt("jointd");
    logger->set_pattern("%^%L%$ %H:%M:%S.%e %v");
  }
  logger->set_level(spdlog::level::from_str(level));
  spdlog::set_default_logger(logger);
}

// What to print instead of running: the config reference, the plugins' declarations as JSON, or
// one folder's plugins' parameter tables as Markdown.
struct Descriptions {
  bool config = false;
  bool plugins_json = false;
  std::string plugin_reference_dir;
  bool asked() const { return config || plugins_json || !plugin_reference_dir.empty(); }
};

void add_description_options(CLI::App& cli, Descriptions& describe, CLI::Option* config) {
  cli.add_flag("--describe", describe.plugins_json,
               "print every loadable plugin's parameter declarations as JSON, then exit");
  cli.add_option("--plugin-reference", describe.plugin_reference_dir,
                 "print the parameter tables of the plugins in this folder as Markdown "
                 "(docs/configuration.md), then exit")
      ->check(CLI::ExistingDirectory);
  cli.add_flag("--describe-config", describe.config,
               "print the reference of the config sections and counters as Markdown, then exit")
      ->excludes(config);
}

int print_descriptions(const Descriptions& describe,
                       std::vector<std::filesystem::path> plugin_dirs) {
  if (describe.config) {
    std::fputs(jointd::app::config_reference(jointd::app::backend_config_reference(),
                                             jointd::app::backend_counter_reference())
                   .c_str(),
               stdout);
  } else if (!describe.plugin_reference_dir.empty()) {
    const std::filesystem::path dir = describe.plugin_reference_dir;
    std::fputs(jointd::loader::describe_plugins_markdown(std::span(&dir, 1)).c_str(), stdout);
  } else {
    for (auto& dir : jointd::app::default_plugin_dirs()) plugin_dirs.push_back(std::move(dir));
    std::fputs(jointd::loader::describe_plugins_json(plugin_dirs).c_str(), stdout);
  }
  return jointd::app::kExitOk;
}

int run(int argc, char** argv) {
  CLI::App cli{"jointd: real-time joint control with learning feed-forward controllers"};
  jointd::app::RunOptions options;
  std::string log_level = "info";
  std::vector<std::string> plugin_dirs;
  Descriptions describe;
  CLI::Option* config = cli.add_option("-c,--config", options.config,
                                       "YAML configuration file (required unless --describe, "
                                       "--describe-config or --plugin-reference)")
                            ->check(CLI::ExistingFile);
  add_description_options(cli, describe, config);
  cli.add_flag("--lockstep", options.lockstep,
               "step the simulation as fast as it runs instead of in real time");
  cli.add_option("--duration", options.duration_s, "stop after this many seconds (0 = never)")
      ->check(CLI::NonNegativeNumber);
  cli.add_option("--report", options.report, "write the run's report as JSON to this file");
  cli.add_option("--telemetry", options.telemetry_csv, "write telemetry as CSV to this file");
  cli.add_option("--record", options.record,
                 "record the live view's channels to this MCAP file (opens in Foxglove)");
  cli.add_option("--plugin-dir", plugin_dirs, "search controller plugins here first");
  cli.add_option("--steady-cycles", options.steady_cycles,
                 "cycles at the end that count as steady state in the report");
  cli.add_flag("--check", options.check_only, "validate the configuration and plugins, then exit");
  cli.add_option("--log-level", log_level, "trace, debug, info, warn, error");
  try {
    cli.parse(argc, argv);
    if (!describe.asked() && config->count() == 0) throw CLI::RequiredError(config->get_name());
  } catch (const CLI::ParseError& e) {
    return cli.exit(e) == 0 ? 0 : jointd::app::kExitConfigError;
  }
  for (const auto& dir : plugin_dirs) options.plugin_dirs.emplace_back(dir);
  if (describe.asked()) return print_descriptions(describe, options.plugin_dirs);
  set_up_logging(log_level);
  return jointd::app::run_daemon(options, jointd::app::backend_registry());
}

}  // namespace

// What escapes the run (a description that cannot be printed, memory) is said and exits 1, not
// std::terminate's abort; the daemon itself catches its own (Daemon::run).
int main(int argc, char** argv) {
  try {
    return run(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "jointd: %s\n", e.what());
    return jointd::app::kExitRuntimeError;
  }
}
