// SPDX-License-Identifier: MIT
#include "perimeter/io/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "perimeter/control/spacing_feasible.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/curve/expression.hpp"
#include "perimeter/curve/expression_function.hpp"
#include "perimeter/io/input_file.hpp"
#include "perimeter/io/scenario_fields.hpp"
#include "perimeter/io/scenario_internal.hpp"
#include "perimeter/io/yaml_reader.hpp"
#include "perimeter/sensing/registry.hpp"

namespace perimeter::io {

namespace {

using namespace scenario_detail;  // limits, num()

// Every message is "source:line:col: field: ..." (io/yaml_reader.hpp).
using Reader = YamlReader;

curve::Curve build_unscaled_curve(const Reader& rd, const YAML::Node& node, CurveSpec& spec);

// The curve section; `scale: s` makes it s Gamma (curve::scale_curve).
curve::Curve build_curve(const Reader& rd, const YAML::Node& node, CurveSpec& spec) {
  rd.expect_map(node, "curve", {"preset", "a", "b", "c", "d", "e", "alpha1", "phi", "sigma", "scale"});
  if (node["scale"]) {
    spec.scale = rd.positive(node["scale"], "curve.scale");
    if (!(spec.scale >= kMinScale && spec.scale <= kMaxScale)) {
      rd.fail(node["scale"], "curve.scale", "expected a number from " + num(kMinScale) + " to " + num(kMaxScale) +
                                                ", got " + node["scale"].Scalar());
    }
  }
  return curve::scale_curve(build_unscaled_curve(rd, node, spec), spec.scale);
}

curve::Curve build_unscaled_curve(const Reader& rd, const YAML::Node& node, CurveSpec& spec) {
  const bool has_preset = bool(node["preset"]);
  const bool has_expr = node["alpha1"] || node["phi"];
  if (has_preset && has_expr) {
    rd.fail(node, "curve", "give either 'preset' or the expressions 'alpha1' and 'phi', not both");
  }
  if (has_preset) {
    if (node["sigma"]) rd.fail(node["sigma"], "curve.sigma", "sigma goes with expressions; the paper preset has sigma = 1");
    spec.preset = rd.text(node["preset"], "curve.preset");
    if (spec.preset != "paper") {
      rd.fail(node["preset"], "curve.preset", "unknown preset '" + spec.preset + "' (expected: paper)");
    }
    double* params[] = {&spec.paper.a, &spec.paper.b, &spec.paper.c, &spec.paper.d, &spec.paper.e};
    const char* names[] = {"a", "b", "c", "d", "e"};
    for (int k = 0; k < 5; ++k) {
      if (node[names[k]]) *params[k] = rd.number(node[names[k]], std::string("curve.") + names[k]);
    }
    return curve::make_paper_curve(spec.paper);
  }
  for (const char* k : {"a", "b", "c", "d", "e"}) {
    if (node[k]) rd.fail(node[k], std::string("curve.") + k, "preset parameters need 'preset: paper'");
  }
  if (!node["alpha1"] || !node["phi"]) {
    rd.fail(node, "curve", "expected 'preset: paper', or both 'alpha1' and 'phi' (expressions in x, y)");
  }
  auto compile = [&](const char* key, std::string& out) {
    const YAML::Node n = node[key];
    out = rd.text(n, std::string("curve.") + key);
    try {
      return curve::make_expression_function(out);
    } catch (const curve::ExpressionError& e) {
      rd.fail(n, std::string("curve.") + key,
              "invalid expression at column " + std::to_string(e.column()) + ": " + e.reason() +
                  "\n    " + out + "\n    " + std::string(e.column() > 0 ? e.column() - 1 : 0, ' ') + "^");
    }
  };
  auto alpha1 = compile("alpha1", spec.alpha1);
  auto phi = compile("phi", spec.phi);
  spec.sigma = node["sigma"] ? rd.number(node["sigma"], "curve.sigma") : 1.0;
  if (spec.sigma == 0.0) {
    rd.fail(node["sigma"], "curve.sigma", "must not be 0 (eq. (2): alpha2 = sigma z - phi with sigma != 0)");
  }
  // Gamma lies at z = phi / sigma: a tiny sigma puts it at z = +-inf (phi /
  // sigma overflows), a huge one flattens it onto z = 0 at machine precision.
  if (!(std::abs(spec.sigma) >= kMinSigma && std::abs(spec.sigma) <= kMaxSigma)) {
    rd.fail(node["sigma"], "curve.sigma",
            "|sigma| = " + num(std::abs(spec.sigma)) + " is outside [" + num(kMinSigma) + ", " + num(kMaxSigma) +
                "]: Gamma lies at z = phi / sigma (eq. (2)), which overflows or loses all precision");
  }
  return curve::Curve(std::move(alpha1), std::move(phi), spec.sigma);
}

void read_control(const Reader& rd, const YAML::Node& node, Scenario& sc) {
  scenario_fields::read_section(rd, node, "control", sc);
}

void read_simulation(const Reader& rd, const YAML::Node& node, Scenario& sc) {
  scenario_fields::read_section(rd, node, "simulation", sc);
}

// The run's length, with the dt the run really uses (a quadrotor's is
// 1 / pipeline.control_rate, set by read_pipeline): checked before the team
// is generated or anything is run.
void check_run_length(const Reader& rd, const YAML::Node& at, const Scenario& sc) {
  const double steps = sc.simulation.duration / sc.simulation.dt;
  if (!(steps <= static_cast<double>(kMaxSteps))) {
    rd.fail(at, "simulation", "duration / dt = " + num(sc.simulation.duration) + " s / " + num(sc.simulation.dt) +
                                  " s = " + num(steps) + " steps; expected at most " + std::to_string(kMaxSteps) +
                                  (sc.model == config::Model::quadrotor ? " (dt = 1 / pipeline.control_rate; shorten duration)"
                                                           : " (raise dt or shorten duration)"));
  }
  if (sc.model == config::Model::quadrotor) {
    const double ticks = sc.simulation.duration * static_cast<double>(sc.pipeline.physics_rate);
    if (!(ticks <= kMaxPhysicsTicks)) {
      rd.fail(at, "simulation", "duration * pipeline.physics_rate = " + num(sc.simulation.duration) + " s * " +
                                    std::to_string(sc.pipeline.physics_rate) + " Hz = " + num(ticks) +
                                    " physics ticks; expected at most " + num(kMaxPhysicsTicks) +
                                    " (shorten duration or lower physics_rate)");
    }
  }
}

void read_vehicle(const Reader& rd, const YAML::Node& node, Scenario& sc) {
  // The preset first (the list's order): the overrides keep its inertia J
  // and gains unless given.
  scenario_fields::read_section(rd, node, "vehicle", sc);
  const config::VehicleConfig& v = sc.vehicle;
  if (!(4.0 * v.params.f_max > v.params.mass * v.params.g)) {
    rd.fail(node["f_max"] ? node["f_max"] : node, "vehicle.f_max",
            "4 f_max = " + num(4.0 * v.params.f_max) + " N cannot lift m g = " + num(v.params.mass * v.params.g) +
                " N (expected f_max > m g / 4)");
  }
}

void read_pipeline(const Reader& rd, const YAML::Node& node, bool dt_given, Scenario& sc) {
  config::PipelineConfig& p = sc.pipeline;
  p.seed = sc.seed;
  if (node) {
    scenario_fields::read_section(rd, node, "pipeline", sc);  // `none` switches a limit off
  }
  // The control period is simulation.dt; give it either way, not two ways.
  if (node && node["control_rate"]) {
    const YAML::Node rate_node = node["control_rate"];
    if (dt_given && std::abs(sc.simulation.dt * static_cast<double>(p.control_rate) - 1.0) > 1e-9) {
      rd.fail(rate_node, "pipeline.control_rate",
              std::to_string(p.control_rate) + " Hz disagrees with simulation.dt = " + num(sc.simulation.dt) +
                  " s (the control period; give one of them)");
    }
  } else {
    const double r = std::round(1.0 / sc.simulation.dt);
    if (!(r >= 1.0) || std::abs(r * sc.simulation.dt - 1.0) > 1e-9) {
      throw InputError(sc.source + ": simulation.dt: with model quadrotor the control period must be 1 / (an integer "
                       "rate in Hz), got " + num(sc.simulation.dt) + " s (or give pipeline.control_rate)");
    }
    p.control_rate = static_cast<std::int64_t>(r);
  }
  sc.simulation.dt = 1.0 / static_cast<double>(p.control_rate);
  try {
    p.validate();
  } catch (const InputError& e) {
    // "pipeline.<key>: ..." : point at that key when it was given.
    const std::string what = e.what();
    const std::string key = what.substr(9, what.find(':') - 9);
    const YAML::Node at = node && node[key] ? node[key] : node;
    if (at) throw InputError(rd.where(at) + what);
    throw InputError(sc.source + ": " + what);
  }
}

// The sensing layer (docs/sensing.md), after the pipeline: the control
// period is final then (a quadrotor's is 1 / pipeline.control_rate).
void read_sensing(const Reader& rd, const YAML::Node& node, Scenario& sc) {
  config::SensingConfig& s = sc.sensing;
  s.seed = sc.seed;
  if (!node) return;
  scenario_fields::read_section(rd, node, "sensing", sc);
  try {
    s.validate(sc.simulation.dt);
  } catch (const InputError& e) {
    // "sensing.<key>: ...": point at that key.
    const std::string what = e.what();
    const std::string key = what.substr(8, what.find(':') - 8);
    throw InputError(rd.where(node[key] ? node[key] : node) + what);
  }
}

// `spacing:` (docs/spacing.md), after control and simulation (its checks
// use v_max, the saturation and dt) and the curve (the loop it traces).
void read_spacing(const Reader& rd, const YAML::Node& node, Scenario& sc) {
  if (!node) return;
  scenario_fields::read_section(rd, node, "spacing", sc, {"box"});
  config::SpacingConfig& s = sc.spacing;
  if (const YAML::Node b = node["box"]) {
    if (!b.IsSequence() || b.size() != 4) rd.fail(b, "spacing.box", "expected [x_min, x_max, y_min, y_max] in metres");
    const curve::SamplingBox box{rd.number(b[0], "spacing.box[0]"), rd.number(b[1], "spacing.box[1]"),
                                 rd.number(b[2], "spacing.box[2]"), rd.number(b[3], "spacing.box[3]")};
    if (!(box.x_min < box.x_max && box.y_min < box.y_max)) {
      rd.fail(b, "spacing.box", "expected x_min < x_max and y_min < y_max");
    }
    s.box = box;
  }
  try {
    s.validate(sc.team, sc.simulation.dt);
  } catch (const InputError& e) {
    // "spacing.<key>: ...": point at that key.
    const std::string what = e.what();
    const std::string key = what.substr(8, what.find(':') - 8);
    throw InputError(rd.where(node[key] ? node[key] : node) + what);
  }
  if (!s.enabled) return;
  try {
    if (s.box) {
      curve::GammaSamplingParams p;
      p.box = *s.box;
      sc.spacing_arc = curve::ArcLength::of_curve(sc.curve, p);
    } else {
      sc.spacing_arc = curve::ArcLength::of_curve(sc.curve);
    }
  } catch (const InputError& e) {
    rd.fail(node["box"] ? node["box"] : node, "spacing.box",
            std::string(e.what()) + " (the spacing phase is the arc length along a closed loop of Gamma)");
  }
}

// spacing.nominal_speed's default near the capacity bound (docs/spacing.md),
// after the team: 0.75 v_max, unless the team placed evenly along Gamma is
// slowed by Def. 3 (L / N < R: the robot ahead detected) to rho_min < 1
// (control::even_spacing_rho, the controller itself evaluated there); then the
// team circulates at most at rho_min max_speed, and v_c is kReachableShare of
// that, so that the compensation (c_i <= max_speed / v_c) can reach it.
constexpr double kReachableShare = 0.9;

void resolve_nominal_speed(const Reader& rd, const YAML::Node& node, Scenario& sc) {
  config::SpacingConfig& s = sc.spacing;
  if (!s.enabled || s.nominal_speed || !sc.spacing_arc || sc.robots.size() < 2) return;
  std::vector<control::RobotParams> params;
  std::vector<control::RobotId> ids;
  for (const config::RobotSpec& r : sc.robots) {
    params.push_back(r.params);
    ids.push_back(r.id);
  }
  const control::Controller controller(sc.curve, sc.team);
  const control::EvenSpacingRho e = control::even_spacing_rho(controller, *sc.spacing_arc, params, ids, 4, control::EvenPlacement::equal_chords);
  const control::SpacingParams p = s.resolve(sc.team.v_max);
  const double reachable = e.min_rho * p.max_speed;
  const std::string why = "at even spacing (L / N = " + num(e.gap) + " m) the robot ahead is within R and Def. 3 slows " +
                          std::to_string(e.slowed) + " of the " + std::to_string(sc.robots.size()) +
                          " robots to rho = " + num(e.min_rho);
  if (!(e.min_rho > 0.0)) {
    sc.notes.push_back("spacing.nominal_speed: the default " + num(p.nominal_speed) + " m/s is kept, but " + why +
                       ": the team cannot circulate at even spacing (too many robots for Gamma: `perimeter check`)");
    return;
  }
  const double v = kReachableShare * reachable;
  if (!(v < p.nominal_speed)) return;
  const double vc = s.min_speed && *s.min_speed > v ? *s.min_speed : v;  // a given lower clamp wins
  s.nominal_speed = vc;
  sc.notes.push_back("spacing.nominal_speed: " + num(vc) + " m/s, not the default 0.75 v_max = " + num(p.nominal_speed) +
                     " m/s: " + why + ", so it circulates at most at rho max_speed = " + num(reachable) +
                     " m/s (docs/spacing.md; give spacing.nominal_speed to choose)");
  try {
    s.validate(sc.team, sc.simulation.dt);
  } catch (const InputError& err) {
    throw InputError(rd.where(node) + err.what());
  }
}

// `failures:` after the team (the ids must be robots of it).
void read_failures(const Reader& rd, const YAML::Node& node, Scenario& sc) {
  if (!node) return;
  if (!node.IsSequence()) rd.fail(node, "failures", "expected a list of {id, at, mode}");
  for (std::size_t k = 0; k < node.size(); ++k) {
    const YAML::Node f = node[k];
    const std::string field = "failures[" + std::to_string(k) + "]";
    rd.expect_map(f, field, {"id", "at", "mode"});
    if (!f["id"]) rd.fail(f, field + ".id", "missing (the id of a robot of the team)");
    if (!f["at"]) rd.fail(f, field + ".at", "missing (the failure time [s])");
    config::RobotFailure r;
    const long long id = rd.integer(f["id"], field + ".id");
    const bool known = std::any_of(sc.robots.begin(), sc.robots.end(), [&](const config::RobotSpec& s) { return s.id == id; });
    if (!known) rd.fail(f["id"], field + ".id", "no robot of the team has id " + std::to_string(id));
    for (const config::RobotFailure& o : sc.failures) {
      if (o.id == id) rd.fail(f["id"], field + ".id", "robot " + std::to_string(id) + " already fails earlier in the list");
    }
    r.id = static_cast<int>(id);
    r.at = rd.number(f["at"], field + ".at");
    if (!(std::isfinite(r.at) && r.at >= 0.0)) rd.fail(f["at"], field + ".at", "expected a finite time >= 0 [s]");
    if (const YAML::Node m = f["mode"]) {
      const std::string v = rd.text(m, field + ".mode");
      if (v == "stop") {
        r.mode = config::FailureMode::stop;
      } else if (v == "leave") {
        r.mode = config::FailureMode::leave;
      } else {
        rd.fail(m, field + ".mode", "unknown mode '" + v + "' (expected stop or leave)");
      }
    }
    sc.failures.push_back(r);
  }
}

// The surveillance metrics (metrics/surveillance.hpp, docs/run_folder.md).
void read_surveillance(const Reader& rd, const YAML::Node& node, Scenario& sc) {
  if (!node) return;
  scenario_fields::read_section(rd, node, "surveillance", sc);
  const config::SurveillanceConfig& s = sc.surveillance;
  try {
    s.validate();
  } catch (const InputError& e) {
    // "surveillance.<key>: ...": point at that key.
    const std::string what = e.what();
    const std::string key = what.substr(13, what.find(':') - 13);
    throw InputError(rd.where(node[key] ? node[key] : node) + what);
  }
}

}  // namespace

// The scenario's name becomes a folder name (runs/<name>-<date>-<time>/):
// one path component of printable characters, never one that leaves runs/.
// Returns what is wrong, or "" when the name is fine.
namespace {
std::string byte_hex(unsigned char c) {  // "0x0a"
  char hex[8];
  std::snprintf(hex, sizeof hex, "0x%02x", c);
  return hex;
}
}  // namespace

std::string scenario_name_problem(const std::string& name) {
  if (name.empty()) return "must not be empty";
  if (name.size() > kMaxNameLength) {
    return "is " + std::to_string(name.size()) + " bytes long; expected at most " + std::to_string(kMaxNameLength);
  }
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '/' || c == '\\') return "must not contain a path separator ('/' or '\\'): it names a folder under runs/";
    if (c < 0x20 || c == 0x7f) return "must not contain control characters (found byte " + byte_hex(c) + ")";
  }
  if (name == "." || name.find("..") != std::string::npos) return "must not contain '..' or be '.'";
  if (const std::size_t at = format::first_invalid_utf8(name); at != std::string::npos) {
    return "is not valid UTF-8 (byte " + byte_hex(static_cast<unsigned char>(name[at])) + " at offset " +
           std::to_string(at) + "): it becomes a folder name and summary.json's name";
  }
  return "";
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& source) {
  Reader rd(source);
  const YAML::Node root = load_yaml(yaml_text, source);
  if (!root || root.IsNull()) throw InputError(source + ": empty scenario (expected curve, team, control, simulation)");
  rd.expect_map(root, "", {"name", "description", "curve", "team", "control", "simulation", "vehicle", "pipeline",
                             "sensing", "flight", "spacing", "failures", "surveillance"});
  Scenario sc;
  sc.source = source;
  sc.name = std::filesystem::path(source).stem().string();
  if (root["name"]) {
    sc.name = rd.text(root["name"], "name");
    if (const std::string why = scenario_name_problem(sc.name); !why.empty()) rd.fail(root["name"], "name", why);
  } else if (const std::string why = scenario_name_problem(sc.name); !why.empty()) {
    throw InputError(source + ": name: the file name's stem '" + sc.name + "' " + why + " (give 'name:')");
  }
  if (root["description"]) (void)rd.text(root["description"], "description");
  if (!root["curve"]) rd.fail(root, "curve", "missing section (preset or expressions)");
  if (!root["team"]) rd.fail(root, "team", "missing section (augmented_radius and robots)");
  sc.curve = build_curve(rd, root["curve"], sc.curve_spec);
  // control and simulation first: generators use the seed, validation uses dt.
  if (root["control"]) read_control(rd, root["control"], sc);
  if (root["simulation"]) read_simulation(rd, root["simulation"], sc);
  const bool dt_given = root["simulation"] && root["simulation"]["dt"];
  if (sc.model == config::Model::quadrotor) {
    if (root["vehicle"]) read_vehicle(rd, root["vehicle"], sc);
    read_pipeline(rd, root["pipeline"], dt_given, sc);
  } else {
    for (const char* key : {"vehicle", "pipeline"}) {
      if (root[key]) {
        rd.fail(root[key], key, std::string("only used with simulation.model: quadrotor (this scenario's model is ") +
                                    std::string(config::to_string(sc.model)) + ")");
      }
    }
  }
  read_sensing(rd, root["sensing"], sc);
  scenario_detail::read_flight(rd, root["flight"], sc);
  read_spacing(rd, root["spacing"], sc);
  read_surveillance(rd, root["surveillance"], sc);
  check_run_length(rd, root["simulation"] ? root["simulation"] : root, sc);
  scenario_detail::read_team(rd, root["team"], sc);
  read_failures(rd, root["failures"], sc);
  scenario_detail::validate(sc);
  resolve_nominal_speed(rd, root["spacing"], sc);  // on a validated team (the controller is built from it)
  scenario_detail::validate_flight(rd, root["flight"], sc);
  return sc;
}

Scenario load_scenario_file(const std::string& path) {
  return parse_scenario(read_input_file(path, "scenario file", "a scenario file (YAML)"), path);
}

}  // namespace perimeter::io
