#pragma once
// Command registry of the `gripkit` executable. Each cmd_<family>.cpp registers its sub-commands:
//
//   static void add_can(CLI::App& app) { auto* can = app.add_subcommand("can", "..."); ... }
//   GK_REGISTER_COMMAND(can, add_can);
//
// A registrar adds its subcommands to the root app and sets their callbacks. Callbacks report bad input
// by throwing gk::tools::UsageError (exit 2) or gk::tools::Failure (exit 1); main prints one line.

#include <CLI/CLI.hpp>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace gk::tools {

struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
struct Failure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

using Registrar = std::function<void(CLI::App&)>;

struct CommandEntry {
  std::string name;
  Registrar add;
};

std::vector<CommandEntry>& command_registry();

struct RegisterCommand {
  RegisterCommand(std::string name, Registrar add) {
    command_registry().push_back({std::move(name), std::move(add)});
  }
};

// Exit code a command sets for main to return (0 when unset).
int& exit_code();

}  // namespace gk::tools

#define GK_REGISTER_COMMAND(name, fn)                            \
  static const ::gk::tools::RegisterCommand gk_register_##name { \
#name, fn                                                    \
  }
