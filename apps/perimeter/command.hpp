// SPDX-License-Identifier: MIT
#pragma once
// Subcommands of the `perimeter` CLI. Each lives in its own cmd_<name>.cpp
// and registers itself with PERIMETER_COMMAND: its `add` function declares
// the subcommand and its options on the app and sets `action` (run after
// parsing). Actions throw perimeter::InputError for bad input (exit 2).

#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

#include "perimeter/io/scenario.hpp"

namespace perimeter::cli {

using Action = std::function<int()>;
using AddCommand = void (*)(CLI::App& app, Action& action);

/// Registers a subcommand; called from static initialisers, in file order
/// of the link (main sorts by name for --help).
bool register_command(const char* name, AddCommand add);

struct Registered {
  const char* name;
  AddCommand add;
};
std::vector<Registered>& registry();

/// The scenario at `path`, or the built-in default when `path` is empty.
io::Scenario load_scenario(const std::string& path);

/// Prints the scenario's warnings on stderr.
void print_warnings(const io::Scenario& sc);

/// A validator for a text option that holds a number: finite and > 0
/// (`non_negative`: >= 0), with a message naming what was expected,
/// "expected a number > 0, got 'abc'" (CLI11's own prints DBL_MAX).
CLI::Validator number_validator(bool non_negative = false);

}  // namespace perimeter::cli

#define PERIMETER_COMMAND(name, fn) \
  static const bool perimeter_command_registered_##fn = ::perimeter::cli::register_command(name, &fn)
