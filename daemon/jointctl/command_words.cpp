#include "command_words.hpp"

#include <fmt/format.h>
#include <jointd/settings/spelling.hpp>

#include <string_view>
#include <vector>

namespace jointd::jointctl {

namespace {

// Whether `word` is an option of `cli` that takes a value (so the next word is that value).
bool takes_value(const CLI::App& cli, std::string_view word) {
  for (const CLI::Option* option : cli.get_options()) {
    if (option->get_type_size() == 0) continue;  // a flag
    for (const std::string& name : option->get_lnames()) {
      if (word == "--" + name) return true;
    }
    for (const std::string& name : option->get_snames()) {
      if (word == "-" + name) return true;
    }
  }
  return false;
}

}  // namespace

std::string command_list(const CLI::App& cli) {
  std::string list = "the commands:\n";
  for (const CLI::App* command : cli.get_subcommands([](const CLI::App*) { return true; })) {
    list += fmt::format("  {:<10} {}\n", command->get_name(), command->get_description());
  }
  return list;
}

std::optional<std::string> unknown_command(const CLI::App& cli, int argc, char** argv) {
  for (int i = 1; i < argc; ++i) {
    const std::string_view word = argv[i];
    if (word.starts_with("-")) {
      if (takes_value(cli, word) && word.find('=') == std::string_view::npos) ++i;
      continue;
    }
    std::vector<std::string> names;
    for (const CLI::App* command : cli.get_subcommands([](const CLI::App*) { return true; })) {
      if (command->get_name() == word) return std::nullopt;
      names.push_back(command->get_name());
    }
    return fmt::format("jointctl: '{}' is not a command{}; {}", word,
                       settings::did_you_mean(word, names), command_list(cli));
  }
  return std::nullopt;
}

}  // namespace jointd::jointctl
