// SPDX-License-Identifier: MIT
// perimeter schema [--scenario FILE [--style full|minimal|json]]
//   Every scalar field of a scenario file (key, unit, what the reader
//   accepts, default, meaning), from the one field list the reader and the
//   writer use (io/scenario_fields.hpp; docs/scenario_fields.md is its
//   output). With --scenario, that scenario as the reader resolved it.
#include <cstdio>
#include <iostream>

#include "apps/perimeter/command.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/io/scenario_fields.hpp"

namespace perimeter::cli {
namespace {

struct SchemaOptions {
  std::string scenario;
  std::string style = "full";
  bool scenario_given = false;
};

int schema(const SchemaOptions& o) {
  if (!o.scenario_given) {
    if (o.style != "full") throw InputError("--style: only with --scenario (the scenario to write)");
    std::cout << io::scenario_fields::markdown();
    return 0;
  }
  const io::Scenario sc = load_scenario(o.scenario);
  if (o.style == "json") {
    std::cout << io::to_json(sc) << "\n";
  } else {
    io::write_yaml(std::cout, sc, o.style == "minimal" ? io::WriteStyle::minimal : io::WriteStyle::full);
  }
  return 0;
}

void add_schema(CLI::App& app, Action& action) {
  auto o = std::make_shared<SchemaOptions>();
  CLI::App* cmd = app.add_subcommand("schema", "The scenario's fields (units, accepted values, defaults), or a scenario resolved");
  cmd->add_option("--scenario,-s", o->scenario, "Scenario file (YAML); \"\" for the built-in default")
      ->each([o](const std::string&) { o->scenario_given = true; });
  cmd->add_option("--style", o->style, "full (as a run folder's scenario.yaml), minimal (as `perimeter fit` writes) or json")
      ->check(CLI::IsMember({"full", "minimal", "json"}));
  cmd->footer(
      "\nWithout --scenario: a Markdown table per section of every scalar field (docs/scenario_fields.md).\n"
      "With it: the scenario after the reader's defaults, generators and checks, in the chosen style;\n"
      "every style reads back to the same scenario.");
  cmd->callback([o, &action] { action = [o] { return schema(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("schema", add_schema);

}  // namespace perimeter::cli
