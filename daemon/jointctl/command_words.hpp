// jointctl's answer to a word that is none of its commands (`jointctl status`, `jointctl daemon
// stop`): the commands it has, and the nearest one to a typo, instead of CLI11's "A subcommand is
// required".
#pragma once

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

namespace jointd::jointctl {

// The message for the command line `argc`/`argv` when its first word that is no option is not a
// subcommand of `cli`; nothing when it is one (or there is none).
std::optional<std::string> unknown_command(const CLI::App& cli, int argc, char** argv);

// "the commands: joints (list the joints ...), params (...)", one a line.
std::string command_list(const CLI::App& cli);

}  // namespace jointd::jointctl
