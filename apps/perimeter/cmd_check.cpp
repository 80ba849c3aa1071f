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
  return analysis::exit_code(r.verdict(), o.strict);
}

void add_check(CLI::App& app, Action& action) {
  auto o = std::make_shared<CheckCliOptions>();
  CLI::App* cmd = app.add_subcommand("check", "Check the paper's assumptions (curve form, Assumptions 1-3, parameters, capacity)");
  cmd->add_option("scenario", o->scenario, "Scenario file (YAML); default: the built-in six-robot scenario");
  cmd->add_flag("--json", o->json, "Print the report as JSON");
  cmd->add_flag("--strict", o->strict, "Caveats fail too (exit 1 instead of 3)");
  cmd->add_option("--pairs", o->pairs, "Assumption 3: number of sampled pairs (default 2000)")->check(CLI::PositiveNumber);
  cmd->add_option("--grid", o->grid, "Cells of the tracing grid along the search box (default 400)")->check(CLI::Range(50, 2000));
  cmd->footer("\nVerdicts and exit status (docs/check.md):\n"
              "  0  holds: every check passes\n"
              "  3  holds with caveats: no check fails, some warn ([warn]: e.g. branches of Gamma closer than\n"
              "     2r~ + eps, a slow circulation speed on Gamma, 2 v_max dt >= eps, a team too large to simulate);\n"
              "     --strict turns these into 1\n"
              "  1  fails: some guarantee does not hold (the report says which, where, and a counter-example:\n"
              "     the robots' ids, positions, the time and the distance they reach)\n"
              "  2  bad input (no report)\n"
              "--json prints one entry per check (checks[]: id, status pass|caveat|fail, message,\n"
              "counter_example) and the verdict, besides the keys of earlier versions (ok, findings, ...).");
  cmd->callback([o, &action] { action = [o] { return check(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("check", add_check);

}  // namespace perimeter::cli
