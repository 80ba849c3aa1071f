// SPDX-License-Identifier: MIT
// perimeter control --scenario S --positions P.csv
#include <cstdio>

#include "apps/perimeter/command.hpp"
#include "perimeter/core/format.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/io/positions_csv.hpp"

namespace perimeter::cli {
namespace {

struct ControlOptions {
  std::string scenario;
  std::string positions;
};

int control_step(const ControlOptions& opt) {
  const io::Scenario sc = load_scenario(opt.scenario);
  const std::vector<config::RobotSpec> robots = io::read_positions_csv(opt.positions, sc);
  const control::Controller controller(sc.curve, sc.team);
  std::vector<Vec3> others;
  std::vector<control::RobotId> other_ids;
  others.reserve(robots.size());
  other_ids.reserve(robots.size());
  std::string out = "id,ux,uy,uz,phi,lambda,rho,vx,vy,vz\n";
  for (std::size_t i = 0; i < robots.size(); ++i) {
    // Robot i is handed every other robot; the controller keeps those within
    // R_i (Def. 1), as its sensing would.
    others.clear();
    other_ids.clear();
    for (std::size_t j = 0; j < robots.size(); ++j) {
      if (j != i) {
        others.push_back(robots[j].position);
        other_ids.push_back(robots[j].id);
      }
    }
    control::ControlOutput o;
    controller.compute(robots[i].position, robots[i].id, robots[i].params, others, other_ids, o);
    if (!o.finite()) {
      throw InputError(opt.positions + ": robot " + std::to_string(robots[i].id) +
                       ": the curve is not finite at its position (the expressions are undefined there)");
    }
    out += std::to_string(robots[i].id);
    for (const double v : {o.u.x(), o.u.y(), o.u.z(), o.phi, o.lambda, o.rho, o.v.x(), o.v.y(), o.v.z()}) {
      out += ',';
      format::append_general(out, v, 17);
    }
    out += '\n';
  }
  std::fwrite(out.data(), 1, out.size(), stdout);
  return 0;
}

void add_control(CLI::App& app, Action& action) {
  auto o = std::make_shared<ControlOptions>();
  CLI::App* cmd = app.add_subcommand("control", "Compute one control step (eq. 4-5) for given positions");
  cmd->add_option("--scenario,-s", o->scenario, "Scenario file (YAML): curve, team and control parameters")->required();
  cmd->add_option("--positions,-p", o->positions, "CSV with header id,x,y,z: one row per robot of the scenario")
      ->required();
  cmd->footer(
      "\nPrints CSV: id,ux,uy,uz,phi,lambda,rho,vx,vy,vz, where u is eq. (4) before the\n"
      "velocity limit, phi/lambda/rho the modulation of eq. (5), v the limited command (%.17g).");
  cmd->callback([o, &action] { action = [o] { return control_step(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("control", add_control);

}  // namespace perimeter::cli
