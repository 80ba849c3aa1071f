// SPDX-License-Identifier: MIT
// perimeter fit POINTS.csv [-o OUT.yaml] [--tolerance T] [--harmonics K] [--robots N] [--json]
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "apps/perimeter/command.hpp"
#include "perimeter/analysis/check.hpp"
#include "perimeter/io/json_text.hpp"
#include "perimeter/analysis/fit.hpp"
#include "perimeter/core/error.hpp"

namespace perimeter::cli {
namespace {

struct FitCliOptions {
  std::string points;
  std::string out;
  std::string name;
  std::string starts;
  std::string saturation;
  std::string model;
  bool json = false;
  bool no_check = false;
  analysis::FitParams fit;
  analysis::FitTeamParams team;
};

std::string g(double v, int prec = 4) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", prec, v);
  return b;
}

void write_atomically(const std::string& path, const std::string& text) {
  const std::string tmp = path + ".tmp";
  {
    std::ofstream f(tmp, std::ios::binary | std::ios::trunc);
    if (!f) throw InputError(path + ": cannot write the scenario file");
    f << text;
    if (!f.flush()) throw InputError(path + ": cannot write the scenario file");
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) throw InputError(path + ": cannot write the scenario file (" + ec.message() + ")");
}

int fit(const FitCliOptions& o) {
  if (!o.name.empty()) {
    if (const std::string why = io::scenario_name_problem(o.name); !why.empty()) throw InputError("--name: " + why);
  }
  analysis::FitTeamParams team = o.team;
  if (!o.saturation.empty() && !control::parse_saturation(o.saturation, team.team.saturation))
    throw InputError("--saturation: expected clip, scaled or normalize, got '" + o.saturation + "'");
  team.team.validate();
  analysis::FitParams params = o.fit;
  if (!o.model.empty() && !analysis::parse_fit_model(o.model, params.model))
    throw InputError("--model: expected auto, polar or blobs, got '" + o.model + "'");
  if (!o.starts.empty()) {
    for (const analysis::SitePoint& p : analysis::read_site_csv(o.starts)) team.starts.push_back(p.p);
    team.starts_source = o.starts;
  }
  const std::vector<analysis::SitePoint> pts = analysis::read_site_csv(o.points);
  const analysis::FitResult r = analysis::fit_curve(pts, params, o.points);
  const std::filesystem::path in_path(o.points);
  const std::string out = !o.out.empty() ? o.out : in_path.stem().string() + ".yaml";
  const std::string name = !o.name.empty() ? o.name : in_path.stem().string();
  {
    std::error_code ec;
    if (std::filesystem::equivalent(in_path, out, ec)) throw InputError(out + ": is the points file; choose another -o");
  }

  nlohmann::json j;
  j["points"] = o.points;
  j["samples"] = pts.size();
  j["ordered"] = r.ordered;
  j["order_method"] = r.order_method;
  j["model"] = analysis::to_string(r.model);
  if (r.model == analysis::FitModel::blobs) {
    j["sigma"] = r.sigma;
    j["blobs"] = r.blobs;
  }
  j["centre"] = {r.centre.x(), r.centre.y()};
  j["kernel_margin"] = r.kernel_margin;
  j["scale"] = r.scale;
  j["harmonics"] = r.harmonics;
  j["blend_order"] = r.blend_order;
  j["c0"] = r.c0;
  j["tolerance"] = o.fit.tolerance;
  j["max_distance"] = r.max_distance;
  j["rms_distance"] = r.rms_distance;
  j["worst_line"] = pts[r.worst].line;
  j["within_tolerance"] = r.within_tolerance;
  j["length"] = r.length;
  j["alpha1"] = r.alpha1;
  j["phi"] = r.phi;
  j["notes"] = r.notes;

  std::string text = "perimeter fit " + o.points + ": " + std::to_string(pts.size()) + " samples (" + r.order_method + ")\n";
  if (r.model == analysis::FitModel::blobs) {
    text += "  curve       blob model: " + std::to_string(r.blobs) + " Gaussians of sigma = " + g(r.sigma) +
            " m over the enclosed area (frame centre (" + g(r.centre.x(), 6) + ", " + g(r.centre.y(), 6) +
            ")), length of Gamma " + g(r.length) + " m\n";
  } else {
    text += "  centre      (" + g(r.centre.x(), 6) + ", " + g(r.centre.y(), 6) + "): the samples are star-shaped about it (" +
            g(r.kernel_margin) + " m inside every edge line of the sample polygon)\n";
    text += "  curve       K = " + std::to_string(r.harmonics) + " harmonics, blend order N = " + std::to_string(r.blend_order) +
            ", length of Gamma " + g(r.length) + " m\n";
  }
  text += "  distances   samples to Gamma: max " + g(r.max_distance) + " m (line " + std::to_string(pts[r.worst].line) +
          "), RMS " + g(r.rms_distance) + " m: " +
          (r.within_tolerance ? "within" : "NOT within") + " the tolerance " + g(o.fit.tolerance) + " m\n";
  for (const auto& n : r.notes) text += "  note        " + n + "\n";

  auto emit = [&](int code) {
    j["exit_status"] = code;
    if (o.json) std::fputs(io::json_text(j).c_str(), stdout);
    else std::fputs(text.c_str(), stdout);
    return code;
  };
  if (!r.within_tolerance) {
    text += r.model == analysis::FitModel::blobs
                ? "result: no scenario written: the fitted curve misses a sample by more than the tolerance (raise --tolerance,\n"
                  "        or round the outline's corners: the Gaussians cannot follow a corner much sharper than their width)\n"
                : "result: no scenario written: the fitted curve misses a sample by more than the tolerance (raise --tolerance,\n"
                  "        or --harmonics up to 40 if the samples are accurate)\n";
    j["written"] = nullptr;
    return emit(1);
  }
  const analysis::FitTeam fteam = analysis::make_fit_team(r, team, o.points);
  const std::string yaml = analysis::fit_scenario_yaml(r, team, fteam, name, o.points);
  const io::Scenario sc = io::parse_scenario(yaml, out);  // the file as perimeter run will read it
  j["robots"] = fteam.starts.size();
  j["arc_bound"] = fteam.arc_bound;
  j["chord_bound"] = fteam.chord_bound;
  j["duration"] = fteam.duration;
  text += "  team        " + fteam.note + " (arc bound " + std::to_string(fteam.arc_bound) + ", chord packing " +
          std::to_string(fteam.chord_bound) + "); duration " + g(fteam.duration) + " s\n";
  int code = 0;
  if (!o.no_check) {
    analysis::CheckOptions copt;
    copt.seed = sc.seed;
    const analysis::CheckReport rep = analysis::check_scenario(sc, copt);
    j["check"] = {{"ok", rep.ok()}, {"warnings", rep.warnings()}, {"critical_points", rep.critical_points.size()}};
    std::string failing;
    for (const auto& f : rep.findings)
      if (f.status != analysis::Status::pass)
        text += std::string("  check       [") + analysis::to_string(f.status) + "] " + f.name + ": " + f.message + "\n";
    text += std::string("  check       ") + (rep.ok() ? "every guarantee holds" : "some guarantee does NOT hold") + " (" +
            std::to_string(rep.warnings()) + " warning(s), " + std::to_string(rep.critical_points.size()) +
            " critical point(s) of alpha1, Assumption 3 held for " + std::to_string(rep.assumption3.holds) + "/" +
            std::to_string(rep.assumption3.pairs) + " pairs)\n";
    if (!rep.ok()) code = 1;
  }
  write_atomically(out, yaml);
  j["written"] = out;
  text += "wrote " + out + (code ? " (perimeter check fails: see above)\n" : "\n");
  return emit(code);
}

void add_fit(CLI::App& app, Action& action) {
  auto o = std::make_shared<FitCliOptions>();
  CLI::App* cmd = app.add_subcommand("fit", "Fit a curve (alpha1, Phi) to samples of a closed 3D curve and write a scenario");
  cmd->add_option("points", o->points, "CSV of x,y,z rows (optional header x,y,z; rows in any order)")->required();
  cmd->add_option("-o,--out", o->out, "Scenario to write (default: <points stem>.yaml in the current folder)");
  cmd->add_option("--tolerance", o->fit.tolerance, "Every sample within this 3D distance of Gamma [m] (default 0.1)")
      ->check(number_validator());
  cmd->add_option("--harmonics", o->fit.harmonics, "Harmonics K of the Fourier series (default: the fewest that meet the tolerance)")
      ->check(CLI::Range(1, 40));
  cmd->add_option("--model", o->model,
                  "auto (default): the polar model when the samples are star-shaped, else blobs; polar; blobs "
                  "(Gaussians over the enclosed area: any simple outline, a U-shaped building)");
  cmd->add_option("--smoothing", o->fit.smoothing, "Roughness penalty lambda (default 1e-7)")->check(number_validator(true));
  cmd->add_option("--max-gap", o->fit.max_gap, "Samples do not close when one gap exceeds this many median spacings (default 4)")
      ->check(number_validator())->check(CLI::Range(1.0001, 1e6));
  cmd->add_option("--robots", o->team.robots, "Team size (default: about 60% of floor(L / (2 r~ + eps)))")->check(CLI::Range(1, 100000));
  cmd->add_option("--offset", o->team.offset, "Starts this far outside Gamma [m] (default 1)")->check(number_validator());
  cmd->add_option("--duration", o->team.duration, "Simulated seconds in the scenario (default: from the offset)")
      ->check(number_validator());
  cmd->add_option("--starts", o->starts, "CSV of the team's start positions, x,y,z rows (default: evenly spaced --offset outside Gamma)");
  cmd->add_option("--augmented-radius", o->team.team.augmented_radius, "r~ [m], Def. 2 (default 0.6)")->check(number_validator());
  cmd->add_option("--epsilon", o->team.team.epsilon, "eps [m], Defs 3-4 (default 0.1)")->check(number_validator());
  cmd->add_option("--radius", o->team.robot.radius, "Every robot's body radius r_i [m] (default 0.25)")->check(number_validator());
  cmd->add_option("--sensing-radius", o->team.robot.sensing_radius, "Every robot's sensing radius R_i [m] (default 1.4)")
      ->check(number_validator());
  cmd->add_option("--v-max", o->team.team.v_max, "Velocity limit [m/s] (default 0.2)")->check(number_validator());
  cmd->add_option("--saturation", o->saturation, "How the limit applies: clip | scaled | normalize (default clip)");
  cmd->add_option("--name", o->name, "Scenario name (default: the points file's stem)");
  cmd->add_flag("--no-check", o->no_check, "Do not run perimeter check on the result");
  cmd->add_flag("--json", o->json, "Print the result as JSON");
  cmd->footer("\nThe curve: alpha1 = kappa (s W(theta) - 1) about a centre from which the samples are star-shaped (or,\n"
              "for any other outline, kappa (1 + beta |u|^2 - sum of Gaussians over the enclosed area)), and\n"
              "alpha2 = z - Phi(x, y), both smooth expressions (docs/curve_tools.md). The team (defaults): r~ = 0.6 m,\n"
              "eps = 0.1 m, r = 0.25 m, R = 1.4 m, v_max = 0.2 m/s, clip (docs/saturation.md); starts evenly spaced --offset outside Gamma\n"
              "and 0.5 m above it, or the positions of --starts (pairwise more than 2 r~ + eps apart).\n"
              "Exit status: 0 written and perimeter check passes; 1 not within the tolerance (nothing written) or\n"
              "the check fails (written); 2 bad input (file, CSV, too few/duplicate/collinear samples, not closed,\n"
              "not star-shaped).");
  cmd->callback([o, &action] { action = [o] { return fit(*o); }; });
}

}  // namespace

PERIMETER_COMMAND("fit", add_fit);

}  // namespace perimeter::cli
