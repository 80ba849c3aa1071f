// SPDX-License-Identifier: MIT
// perimeter check SCENARIO [--json] [--pairs N] [--strict]
#include <cstdio>

#include "apps/perimeter/command.hpp"
#include "perimeter/analysis/check.hpp"

namespace perimeter::cli {
namespace {

struct CheckCliOptions {
  std::string scenario;
  bool json = false;
  bool strict = false;
  std::size_t pairs = 2000;
  int grid = 400;
};

int check(const CheckCliOptions& o) {
  const io::Scenario sc = load_scenario(o.scenario);
  analysis::CheckOptions opt;
  opt.pairs = o.pairs;
  opt.grid_cells = o.grid;
  opt.seed = sc.seed;
  const analysis::CheckReport r = analysis::check_scenario(sc, opt);
  const std::string out = o.json ? analysis::report_json(r) : analysis::report_text(r);
  std::fputs(out.c_str(), stdout);
  if (!r.ok()) return 1;
  if (o.strict && r.warnings() > 0) return 1;
  return 0;
}

void add_check(CLI::App& app, Action& action) {
  auto o = std::make_shared<CheckCliOptions>();
  CLI::App* cmd = app.add_subcommand("check", "Check the paper's assumptions (curve form, Assumptions 1-3, parameters, capacity)");
  cmd->add_option("scenario", o->scenario, "Scenario file (YAML); default: the built-in six-robot scenario");
  cmd->add_flag("--json", o->json, "Print the report as JSON");
  cmd->add_flag("--strict", o->strict, "Exit 1 on warnings too");
  cmd->add_option("--pairs", o->pairs, "Assumption 3: number of sampled pairs (default 2000)")->check(CLI::PositiveNumber);
  cmd->add_option("--grid", o->grid, "Cells of the tracing grid along the search box (default 400)")->check(CLI::Range(50, 2000));
  cmd->footer("\nExit status: 0 every guarantee holds (warnings allowed unless --strict), 1 some does not\n"
              "(the report says what and where), 2 bad input.");
  cmd->callback([o, &action] { action = [o] { return check(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("check", add_check);

}  // namespace perimeter::cli
