// SPDX-License-Identifier: MIT
// perimeter capacity SCENARIO [--runs K] [--min N] [--max N] [--duration S] [--json]
#include <cstdio>

#include "apps/perimeter/command.hpp"
#include "perimeter/analysis/capacity.hpp"

namespace perimeter::cli {
namespace {

struct CapacityCliOptions {
  std::string scenario;
  bool json = false;
  analysis::CapacityOptions opt;
};

int capacity(const CapacityCliOptions& o) {
  const io::Scenario sc = load_scenario(o.scenario);
  analysis::CapacityOptions opt = o.opt;
  opt.seed = sc.seed;
  const analysis::CapacityReport r = analysis::estimate_capacity(sc, opt);
  const std::string out = o.json ? analysis::capacity_json(r) : analysis::capacity_text(r);
  std::fputs(out.c_str(), stdout);
  return 0;
}

void add_capacity(CLI::App& app, Action& action) {
  auto o = std::make_shared<CapacityCliOptions>();
  CLI::App* cmd = app.add_subcommand("capacity", "How many robots fit on the curve: geometric bound and simulated answer");
  cmd->add_option("scenario", o->scenario, "Scenario file (YAML); default: the built-in six-robot scenario");
  cmd->add_option("--runs", o->opt.runs, "Seeded runs per team size (default 5)")->check(CLI::Range(1, 1000));
  cmd->add_option("--min", o->opt.n_min, "Smallest team size (default: chord bound - 1)")->check(CLI::Range(1, 100000));
  cmd->add_option("--max", o->opt.n_max, "Largest team size (default: arc bound + 1)")->check(CLI::Range(1, 100000));
  cmd->add_option("--duration", o->opt.duration, "Seconds per run (default: the scenario's, at least 150)")->check(CLI::PositiveNumber);
  cmd->add_flag("--json", o->json, "Print the result as JSON");
  cmd->footer("\nRandom starts are drawn in the region B of Assumption 1 that holds the scenario's starts, with\n"
              "the team parameters of the scenario (first robot's radius and sensing radius for every robot).");
  cmd->callback([o, &action] {
    if (o->opt.n_min > 0 && o->opt.n_max > 0 && o->opt.n_min > o->opt.n_max)
      throw CLI::ValidationError("--min", "must not exceed --max");
    action = [o] { return capacity(*o); };
  });
}

}  // namespace

PERIMETER_COMMAND("capacity", add_capacity);

}  // namespace perimeter::cli
