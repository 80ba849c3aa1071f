// SPDX-License-Identifier: MIT
#include "perimeter/io/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>
#include <string_view>
#include <unordered_map>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/expression.hpp"
#include "perimeter/curve/expression_function.hpp"
#include "perimeter/io/team_layout.hpp"
#include "perimeter/io/yaml_reader.hpp"
#include "perimeter/sim/neighbour_grid.hpp"

namespace perimeter::io {

namespace {

// Resource limits (docs/limits.md), all checked before anything is
// allocated or run.
constexpr std::size_t kMaxSteps = 100'000'000;
constexpr std::size_t kMaxRobots = 10'000'000;
constexpr double kMaxPhysicsTicks = 1e10;     // quadrotor: duration * physics_rate
constexpr double kMinSigma = 1e-6, kMaxSigma = 1e6;  // |curve.sigma|
constexpr double kMinScale = 1e-6, kMaxScale = 1e6;  // curve.scale
constexpr std::size_t kMaxNameLength = 200;   // scenario name (a folder name under runs/)

// Numbers in messages: 12 significant digits, so that 0.3 + 0.35 reads 0.65.
std::string num(double v) {
  std::ostringstream os;
  os.precision(12);
  os << v;
  return os.str();
}

// Every message is "source:line:col: field: ..." (io/yaml_reader.hpp).
using Reader = YamlReader;

curve::Curve build_unscaled_curve(const Reader& rd, const YAML::Node& node, CurveSpec& spec);

// The scenario's name becomes a folder name (runs/<name>-<date>-<time>/):
// one path component of printable characters, never one that leaves runs/.
// Returns what is wrong, or "" when the name is fine.
std::string name_problem(const std::string& name) {
  if (name.empty()) return "must not be empty";
  if (name.size() > kMaxNameLength) {
    return "is " + std::to_string(name.size()) + " bytes long; expected at most " + std::to_string(kMaxNameLength);
  }
  for (const char ch : name) {
    const auto c = static_cast<unsigned char>(ch);
    if (c == '/' || c == '\\') return "must not contain a path separator ('/' or '\\'): it names a folder under runs/";
    if (c < 0x20 || c == 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02x", c);
      return std::string("must not contain control characters (found byte ") + hex + ")";
    }
  }
  if (name == "." || name.find("..") != std::string::npos) return "must not contain '..' or be '.'";
  return "";
}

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

struct RobotEntry {
  config::RobotSpec spec;
  int line = 0;
};

void read_robot_params(const Reader& rd, const YAML::Node& node, const std::string& field,
                       const char* radius_key, control::RobotParams& p) {
  if (node[radius_key]) p.radius = rd.positive(node[radius_key], field + "." + radius_key);
  if (node["sensing_radius"]) p.sensing_radius = rd.positive(node["sensing_radius"], field + ".sensing_radius");
}

void generate(const Reader& rd, const YAML::Node& g, const std::string& field, const Scenario& sc,
              int& next_id, std::vector<RobotEntry>& out) {
  rd.expect_map(g, field, {"layout", "count", "seed", "center", "radius", "spacing", "columns",
                           "phase", "z_range", "min_separation", "body_radius", "sensing_radius",
                           "first_id", "jitter", "box"});
  if (!g["layout"]) rd.fail(g, field + ".layout", "missing (expected ring, grid, random, on_curve or cloud)");
  if (!g["count"]) rd.fail(g, field + ".count", "missing (how many robots to generate)");
  const std::string layout = rd.text(g["layout"], field + ".layout");
  const long long count = rd.integer(g["count"], field + ".count");
  if (count < 1 || count > static_cast<long long>(kMaxRobots)) {
    rd.fail(g["count"], field + ".count", "expected an integer from 1 to " + std::to_string(kMaxRobots));
  }
  const Vec3 center = g["center"] ? rd.vec3(g["center"], field + ".center") : Vec3(0, 0, 0);
  control::RobotParams params = sc.defaults;
  read_robot_params(rd, g, field, "body_radius", params);
  if (g["first_id"]) {
    const long long f = rd.integer(g["first_id"], field + ".first_id");
    if (f < 0 || f > 2'000'000'000) rd.fail(g["first_id"], field + ".first_id", "expected an integer from 0 to 2000000000");
    next_id = static_cast<int>(f);
  }
  const auto n = static_cast<std::size_t>(count);
  auto check_only = [&](const std::vector<std::string>& keys) {
    for (auto it = g.begin(); it != g.end(); ++it) {
      const std::string k = it->first.Scalar();
      static const std::set<std::string> common = {"layout", "count", "center", "body_radius",
                                                   "sensing_radius", "first_id"};
      if (!common.count(k) && std::find(keys.begin(), keys.end(), k) == keys.end()) {
        rd.fail(it->first, field + "." + k, "not used by layout '" + layout + "'");
      }
    }
  };
  // The layouts themselves are in team_layout.hpp; here, their keys.
  std::vector<Vec3> pts;
  try {
    if (layout == "ring") {
      check_only({"radius", "phase"});
      if (!g["radius"]) rd.fail(g, field + ".radius", "missing (the ring's radius [m])");
      RingLayout o;
      o.count = n;
      o.center = center;
      o.radius = rd.positive(g["radius"], field + ".radius");
      if (g["phase"]) o.phase = rd.number(g["phase"], field + ".phase");
      pts = place_ring(o);
    } else if (layout == "grid") {
      check_only({"spacing", "columns"});
      if (!g["spacing"]) rd.fail(g, field + ".spacing", "missing (distance between neighbours [m])");
      GridLayout o;
      o.count = n;
      o.center = center;
      o.spacing = rd.positive(g["spacing"], field + ".spacing");
      if (g["columns"]) {
        const long long cols = rd.integer(g["columns"], field + ".columns");
        if (cols < 1) rd.fail(g["columns"], field + ".columns", "expected an integer >= 1");
        o.columns = static_cast<std::size_t>(cols);
      }
      pts = place_grid(o);
    } else if (layout == "random") {
      check_only({"seed", "radius", "z_range", "min_separation"});
      if (!g["radius"]) rd.fail(g, field + ".radius", "missing (radius [m] of the disc around center)");
      RandomLayout o;
      o.count = n;
      o.center = center;
      o.radius = rd.positive(g["radius"], field + ".radius");
      o.z_min = o.z_max = center.z();
      if (g["z_range"]) {
        const YAML::Node zr = g["z_range"];
        if (!zr.IsSequence() || zr.size() != 2) rd.fail(zr, field + ".z_range", "expected [z_min, z_max]");
        o.z_min = rd.number(zr[0], field + ".z_range[0]");
        o.z_max = rd.number(zr[1], field + ".z_range[1]");
        if (o.z_max < o.z_min) rd.fail(zr, field + ".z_range", "expected z_min <= z_max");
      }
      // Default: Assumption 1(i), separations > 2 r~ + eps.
      const double d1 = 2.0 * sc.team.augmented_radius + sc.team.epsilon;
      o.min_separation = g["min_separation"] ? rd.positive(g["min_separation"], field + ".min_separation")
                                             : d1 * (1.0 + 1e-6);
      o.seed = sc.seed;
      if (g["seed"]) {
        const long long v = rd.integer(g["seed"], field + ".seed");
        if (v < 0) rd.fail(g["seed"], field + ".seed", "expected an integer >= 0");
        o.seed = static_cast<std::uint64_t>(v);
      }
      pts = place_random(o);
    } else if (layout == "on_curve" || layout == "cloud") {
      const bool on = layout == "on_curve";
      if (on) {
        check_only({"seed", "phase", "jitter", "min_separation", "box"});
      } else {
        check_only({"seed", "radius", "min_separation", "box"});
        if (!g["radius"]) rd.fail(g, field + ".radius", "missing (the tube's radius about Gamma [m])");
      }
      if (g["center"]) rd.fail(g["center"], field + ".center", "not used by layout '" + layout + "' (robots go about Gamma)");
      std::uint64_t seed = sc.seed;
      if (g["seed"]) {
        const long long v = rd.integer(g["seed"], field + ".seed");
        if (v < 0) rd.fail(g["seed"], field + ".seed", "expected an integer >= 0");
        seed = static_cast<std::uint64_t>(v);
      }
      // Default: Assumption 1(i), separations > 2 r~ + eps.
      const double d1 = 2.0 * sc.team.augmented_radius + sc.team.epsilon;
      const double sep = g["min_separation"] ? rd.positive(g["min_separation"], field + ".min_separation") : d1;
      curve::SamplingBox box;
      const bool has_box = bool(g["box"]);
      if (has_box) {
        const YAML::Node b = g["box"];
        if (!b.IsSequence() || b.size() != 4) rd.fail(b, field + ".box", "expected [x_min, x_max, y_min, y_max] in metres");
        box = curve::SamplingBox{rd.number(b[0], field + ".box[0]"), rd.number(b[1], field + ".box[1]"),
                                 rd.number(b[2], field + ".box[2]"), rd.number(b[3], field + ".box[3]")};
        if (!(box.x_min < box.x_max && box.y_min < box.y_max)) {
          rd.fail(b, field + ".box", "expected x_min < x_max and y_min < y_max");
        }
      }
      const TracedLoop loop = trace_longest_loop(sc.curve, has_box ? &box : nullptr);
      if (on) {
        OnCurveLayout o;
        o.count = n;
        o.seed = seed;
        o.min_separation = sep;
        if (g["phase"]) o.phase = rd.number(g["phase"], field + ".phase");
        if (g["jitter"]) o.jitter = rd.number(g["jitter"], field + ".jitter");
        pts = place_on_curve(sc.curve, loop, o);
      } else {
        CloudLayout o;
        o.count = n;
        o.seed = seed;
        o.min_separation = sep;
        o.radius = rd.positive(g["radius"], field + ".radius");
        pts = place_cloud(loop, o);
      }
    } else {
      rd.fail(g["layout"], field + ".layout",
              "unknown layout '" + layout + "' (expected ring, grid, random, on_curve or cloud)");
    }
  } catch (const LayoutError& e) {
    const YAML::Node at = !e.key().empty() && g[e.key()] ? g[e.key()] : g;
    rd.fail(at, e.key().empty() ? field : field + "." + e.key(), e.what());
  }
  for (const Vec3& p : pts) {
    RobotEntry e;
    e.spec.id = next_id++;
    e.spec.position = p;
    e.spec.params = params;
    e.line = 0;
    out.push_back(e);
  }
}

void read_team(const Reader& rd, const YAML::Node& node, Scenario& sc) {
  rd.expect_map(node, "team", {"augmented_radius", "epsilon", "defaults", "robots", "generate"});
  if (!node["augmented_radius"]) rd.fail(node, "team.augmented_radius", "missing (r~ [m], Def. 2)");
  sc.team.augmented_radius = rd.positive(node["augmented_radius"], "team.augmented_radius");
  if (node["epsilon"]) sc.team.epsilon = rd.positive(node["epsilon"], "team.epsilon");
  if (const YAML::Node d = node["defaults"]) {
    rd.expect_map(d, "team.defaults", {"radius", "sensing_radius"});
    read_robot_params(rd, d, "team.defaults", "radius", sc.defaults);
  }
  // The team's size from the counts, before any block is expanded: eight
  // blocks of 10^7 are refused here, not after 8 10^7 robots are made.
  {
    double total = 0.0;
    const YAML::Node list = node["robots"], gen = node["generate"];
    if (list && list.IsSequence()) total += static_cast<double>(list.size());
    std::string parts = list && list.IsSequence() ? std::to_string(list.size()) + " listed" : std::string();
    auto add = [&](const YAML::Node& g, const std::string& field) {
      if (!g.IsMap() || !g["count"]) return;  // generate() reports it
      const long long c = rd.integer(g["count"], field + ".count");
      if (c < 1 || c > static_cast<long long>(kMaxRobots)) {
        rd.fail(g["count"], field + ".count", "expected an integer from 1 to " + std::to_string(kMaxRobots));
      }
      total += static_cast<double>(c);
      parts += (parts.empty() ? "" : " + ") + std::to_string(c);
    };
    if (gen && gen.IsSequence()) {
      for (std::size_t k = 0; k < gen.size(); ++k) add(gen[k], "team.generate[" + std::to_string(k) + "]");
    } else if (gen) {
      add(gen, "team.generate");
    }
    if (total > static_cast<double>(kMaxRobots)) {
      rd.fail(node, "team", parts + " = " + num(total) + " robots; expected at most " + std::to_string(kMaxRobots));
    }
  }
  std::vector<RobotEntry> entries;
  int max_id = -1;
  if (const YAML::Node list = node["robots"]) {
    if (!list.IsSequence()) rd.fail(list, "team.robots", "expected a list of robots, got " + Reader::kind(list));
    for (std::size_t k = 0; k < list.size(); ++k) {
      const YAML::Node r = list[k];
      const std::string field = "team.robots[" + std::to_string(k) + "]";
      rd.expect_map(r, field, {"id", "position", "radius", "sensing_radius"});
      RobotEntry e;
      e.line = rd.line(r);
      if (r["id"]) {
        const long long id = rd.integer(r["id"], field + ".id");
        if (id < 0 || id > 2'000'000'000) rd.fail(r["id"], field + ".id", "expected an integer from 0 to 2000000000");
        e.spec.id = static_cast<int>(id);
      } else {
        e.spec.id = static_cast<int>(k);
      }
      if (!r["position"]) rd.fail(r, field + ".position", "missing ([x, y, z] in metres)");
      e.spec.position = rd.vec3(r["position"], field + ".position");
      e.spec.params = sc.defaults;
      read_robot_params(rd, r, field, "radius", e.spec.params);
      max_id = std::max(max_id, e.spec.id);
      entries.push_back(e);
    }
  }
  if (const YAML::Node gen = node["generate"]) {
    int next_id = max_id + 1;
    if (gen.IsSequence()) {
      for (std::size_t k = 0; k < gen.size(); ++k) {
        generate(rd, gen[k], "team.generate[" + std::to_string(k) + "]", sc, next_id, entries);
      }
    } else {
      generate(rd, gen, "team.generate", sc, next_id, entries);
    }
  }
  if (entries.empty()) rd.fail(node, "team", "no robots: give 'robots' (a list) or 'generate'");
  if (entries.size() > kMaxRobots) rd.fail(node, "team", "more than " + std::to_string(kMaxRobots) + " robots");
  std::unordered_map<int, int> first_line;
  for (const auto& e : entries) {
    const auto [it, inserted] = first_line.emplace(e.spec.id, e.line);
    if (!inserted) {
      std::ostringstream os;
      os << rd.source() << ":" << (e.line ? e.line : 0) << ": team.robots: duplicate id " << e.spec.id
         << " (first at line " << it->second << "); ids must be unique";
      throw InputError(os.str());
    }
  }
  for (auto& e : entries) {
    sc.robots.push_back(e.spec);
    sc.robot_lines.push_back(e.line);
  }
}

void read_control(const Reader& rd, const YAML::Node& node, Scenario& sc) {
  rd.expect_map(node, "control", {"v_max", "saturation", "priority_tolerance"});
  if (node["v_max"]) sc.team.v_max = rd.positive(node["v_max"], "control.v_max");
  if (node["priority_tolerance"]) {
    // Def. 6's tie band (docs/priority.md): a length >= 0.
    const double tol = rd.number(node["priority_tolerance"], "control.priority_tolerance");
    if (!(tol >= 0.0)) {
      rd.fail(node["priority_tolerance"], "control.priority_tolerance",
              "expected a finite length >= 0 [m], got " + num(tol));
    }
    sc.team.priority_tolerance = tol;
  }
  if (node["saturation"]) {
    const std::string s = rd.text(node["saturation"], "control.saturation");
    if (!control::parse_saturation(s, sc.team.saturation)) {
      rd.fail(node["saturation"], "control.saturation",
              "unknown mode '" + s + "' (expected clip, normalize or scaled)");
    }
  }
}

void read_simulation(const Reader& rd, const YAML::Node& node, Scenario& sc) {
  rd.expect_map(node, "simulation", {"model", "dt", "duration", "seed", "convergence_tolerance"});
  if (node["model"]) {
    const std::string m = rd.text(node["model"], "simulation.model");
    if (!config::parse_model(m, sc.model)) {
      rd.fail(node["model"], "simulation.model", "unknown model '" + m + "' (expected kinematic or quadrotor)");
    }
  }
  if (node["dt"]) sc.simulation.dt = rd.positive(node["dt"], "simulation.dt");
  if (node["duration"]) sc.simulation.duration = rd.positive(node["duration"], "simulation.duration");
  if (node["convergence_tolerance"]) {
    sc.simulation.convergence_tolerance =
        rd.positive(node["convergence_tolerance"], "simulation.convergence_tolerance");
  }
  if (node["seed"]) {
    const long long s = rd.integer(node["seed"], "simulation.seed");
    if (s < 0) rd.fail(node["seed"], "simulation.seed", "expected an integer >= 0");
    sc.seed = static_cast<std::uint64_t>(s);
  }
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
  rd.expect_map(node, "vehicle", {"preset", "mass", "arm", "yaw_coefficient", "tau_m", "f_max", "drag", "layout",
                                  "k_q", "k_v", "k_R", "k_Omega"});
  config::VehicleConfig& v = sc.vehicle;
  if (node["preset"]) {
    v.preset = rd.text(node["preset"], "vehicle.preset");
    if (v.preset == "hummingbird") {
      v.params = dynamics::QuadrotorParams::hummingbird();
      v.gains = dynamics::Se3ControllerParams::hummingbird();
    } else if (v.preset == "crazyflie") {
      v.params = dynamics::QuadrotorParams::crazyflie();
      v.gains = dynamics::Se3ControllerParams::crazyflie();
    } else {
      rd.fail(node["preset"], "vehicle.preset", "unknown preset '" + v.preset + "' (expected hummingbird or crazyflie)");
    }
  }
  // Overrides keep the preset's inertia J and gains unless given.
  const std::pair<const char*, double*> positive[] = {
      {"mass", &v.params.mass}, {"arm", &v.params.d},     {"yaw_coefficient", &v.params.c},
      {"f_max", &v.params.f_max}, {"k_q", &v.gains.k_q}, {"k_v", &v.gains.k_v},
      {"k_R", &v.gains.k_R},    {"k_Omega", &v.gains.k_Omega}};
  for (const auto& [key, dst] : positive) {
    if (node[key]) *dst = rd.positive(node[key], std::string("vehicle.") + key);
  }
  const std::pair<const char*, double*> non_negative[] = {{"tau_m", &v.params.tau_m}, {"drag", &v.params.linear_drag}};
  for (const auto& [key, dst] : non_negative) {
    if (!node[key]) continue;
    const std::string field = std::string("vehicle.") + key;
    *dst = rd.number(node[key], field);
    if (*dst < 0.0) rd.fail(node[key], field, "expected a number >= 0, got " + node[key].Scalar());
  }
  if (node["layout"]) {
    const std::string l = rd.text(node["layout"], "vehicle.layout");
    if (l == "plus") {
      v.params.layout = dynamics::RotorLayout::plus;
    } else if (l == "x") {
      v.params.layout = dynamics::RotorLayout::x;
    } else {
      rd.fail(node["layout"], "vehicle.layout", "unknown layout '" + l + "' (expected plus or x)");
    }
  }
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
    rd.expect_map(node, "pipeline", {"physics_rate", "mocap_rate", "mocap_noise", "mocap_latency", "control_rate",
                                     "radio_rate", "radio_latency", "radio_loss", "seed",
                                     "acceleration_limit", "velocity_filter"});
    const std::pair<const char*, std::int64_t*> rates[] = {{"physics_rate", &p.physics_rate},
                                                           {"mocap_rate", &p.mocap_rate},
                                                           {"control_rate", &p.control_rate},
                                                           {"radio_rate", &p.radio_rate}};
    for (const auto& [key, dst] : rates) {
      if (!node[key]) continue;
      const std::string field = std::string("pipeline.") + key;
      const long long r = rd.integer(node[key], field);
      if (r <= 0 || r > 1'000'000) rd.fail(node[key], field, "expected an integer rate from 1 to 1000000 [Hz], got " + node[key].Scalar());
      *dst = r;
    }
    const std::pair<const char*, double*> numbers[] = {{"mocap_noise", &p.mocap_noise},
                                                       {"mocap_latency", &p.mocap_latency},
                                                       {"radio_latency", &p.radio_latency},
                                                       {"radio_loss", &p.radio_loss}};
    for (const auto& [key, dst] : numbers) {
      if (node[key]) *dst = rd.number(node[key], std::string("pipeline.") + key);
    }
    // Optional: a number, or `none` to switch it off.
    const std::pair<const char*, std::optional<double>*> optional[] = {
        {"acceleration_limit", &p.acceleration_limit}, {"velocity_filter", &p.velocity_filter}};
    for (const auto& [key, dst] : optional) {
      const YAML::Node n = node[key];
      if (!n) continue;
      if (n.IsScalar() && n.Scalar() == "none" && n.Tag() != "!") {
        dst->reset();
      } else {
        *dst = rd.positive(n, std::string("pipeline.") + key);
      }
    }
    if (node["seed"]) {
      const long long s = rd.integer(node["seed"], "pipeline.seed");
      if (s < 0) rd.fail(node["seed"], "pipeline.seed", "expected an integer >= 0");
      p.seed = static_cast<std::uint64_t>(s);
    }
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

std::string robot_name(const Scenario& sc, std::size_t i) {
  std::string s = "robot " + std::to_string(sc.robots[i].id);
  if (sc.robot_lines[i] > 0) s += " (line " + std::to_string(sc.robot_lines[i]) + ")";
  return s;
}

// Checks that void no guarantee are errors; those that void the paper's
// guarantees are warnings (the run still happens).
void validate(Scenario& sc) {
  const auto n = sc.robots.size();
  double max_r = 0.0;
  for (const auto& r : sc.robots) max_r = std::max(max_r, r.params.radius);
  const double rt = sc.team.augmented_radius;
  const double d1 = 2.0 * rt + sc.team.epsilon;
  // Def. 2: r~ = r_i + tau_i with tau_i > max_k r_k, i.e. r~ > r_i + max_k r_k.
  bool def2_equal = false;
  for (std::size_t i = 0; i < n; ++i) {
    const double need = sc.robots[i].params.radius + max_r;
    if (rt < need * (1.0 - 1e-12)) {
      throw InputError(sc.source + ": team.augmented_radius: r~ = " + num(rt) + " must exceed r_i + max_j r_j = " +
                       num(need) + " for " + robot_name(sc, i) + " (Def. 2: r~ = r_i + tau_i, tau_i > max r_j)");
    }
    if (rt <= need) def2_equal = true;
  }
  if (def2_equal) {
    sc.warnings.push_back("team.augmented_radius: r~ = " + num(rt) +
                           " = r_i + max_j r_j, the boundary of Def. 2 (which asks for r~ > r_i + max_j r_j), as in the paper's Sec. 5.3");
  }
  std::vector<std::string> low_R;
  for (std::size_t i = 0; i < n; ++i) {
    if (sc.robots[i].params.sensing_radius <= d1 && low_R.size() < 5) low_R.push_back(robot_name(sc, i));
  }
  std::size_t low_R_count = 0;
  for (const auto& r : sc.robots) low_R_count += r.params.sensing_radius <= d1;
  if (low_R_count > 0) {
    std::string who;
    for (const auto& s : low_R) who += (who.empty() ? "" : ", ") + s;
    if (low_R_count > low_R.size()) who += ", ...";
    sc.warnings.push_back("team: sensing_radius <= 2 r~ + eps = " + num(d1) + " for " + std::to_string(low_R_count) +
                          " robot(s) (" + who + "): the modulation is discontinuous at the sensing boundary (Sec. 3 needs R_i > 2 r~ + eps)");
  }
  if (sc.team.v_max * sc.simulation.dt > sc.team.epsilon) {
    sc.warnings.push_back("control.v_max * simulation.dt = " + num(sc.team.v_max * sc.simulation.dt) +
                          " m exceeds epsilon = " + num(sc.team.epsilon) +
                          " m: a robot can cross the emergency band of Def. 4 in one step");
  }
  check_no_overlap(sc.robots, sc.source, sc.robot_lines);

  // Curve values at the starts, and Assumption 1.
  sim::NeighbourGrid grid;
  std::vector<Vec3> pos(n);
  for (std::size_t i = 0; i < n; ++i) pos[i] = sc.robots[i].position;
  std::size_t flat = 0;
  double W = 0.0;  // eq. (6) at the start
  for (std::size_t i = 0; i < n; ++i) {
    const curve::CurveSample s = sc.curve.evaluate(pos[i]);
    if (!std::isfinite(s.alpha1) || !std::isfinite(s.alpha2) || !s.grad_alpha1.allFinite() ||
        !s.grad_alpha2.allFinite()) {
      throw InputError(sc.source + ": curve: not finite at the start of " + robot_name(sc, i) + " (" +
                       num(pos[i].x()) + ", " + num(pos[i].y()) + ", " + num(pos[i].z()) +
                       "): the expressions are undefined there");
    }
    if (s.grad_alpha1.squaredNorm() == 0.0) ++flat;
    // V_i = alpha1^2 + alpha2^2 (Lemma 1) and their sum W (eq. 6) must be
    // finite: |alpha| beyond ~1.3e154 overflows them to inf, which no
    // summary can present as a result.
    const double V = s.alpha1 * s.alpha1 + s.alpha2 * s.alpha2;
    W += V;
    if (!std::isfinite(V) || !std::isfinite(W)) {
      throw InputError(sc.source + ": curve: " +
                       (std::isfinite(V) ? "W = sum of V_i (eq. 6) overflows at the start of " : "V = alpha1^2 + alpha2^2 (Lemma 1) overflows at the start of ") +
                       robot_name(sc, i) + " (" + num(pos[i].x()) + ", " + num(pos[i].y()) + ", " + num(pos[i].z()) +
                       "): alpha1 = " + num(s.alpha1) + ", alpha2 = " + num(s.alpha2) +
                       " (curve.alpha1 and curve.phi must stay well below 1e154 where the robots are)");
    }
  }
  if (flat > 0) {
    sc.warnings.push_back("team: grad alpha1 = 0 at the start of " + std::to_string(flat) +
                          " robot(s) (Assumption 1(ii))");
  }
  grid.build(pos, d1);
  std::vector<std::uint32_t> cand;
  double closest = std::numeric_limits<double>::infinity();
  std::size_t ci = 0, cj = 0;
  for (std::size_t i = 0; i < n; ++i) {
    cand.clear();
    grid.candidates(i, cand);
    for (const auto j : cand) {
      const double d = (pos[i] - pos[j]).norm();
      if (j > i && d < closest) {
        closest = d;
        ci = i;
        cj = j;
      }
    }
  }
  if (closest <= d1) {
    sc.warnings.push_back("team: " + robot_name(sc, ci) + " and " + robot_name(sc, cj) + " start " + num(closest) +
                          " m apart, not more than 2 r~ + eps = " + num(d1) + " (Assumption 1(i))");
  }
}

}  // namespace

void check_no_overlap(const std::vector<config::RobotSpec>& robots, const std::string& source,
                      const std::vector<int>& lines) {
  const std::size_t n = robots.size();
  double max_r = 0.0;
  std::vector<Vec3> pos(n);
  for (std::size_t i = 0; i < n; ++i) {
    max_r = std::max(max_r, robots[i].params.radius);
    pos[i] = robots[i].position;
  }
  sim::NeighbourGrid grid;
  grid.build(pos, std::max(2.0 * max_r, 1e-9));
  std::vector<std::uint32_t> cand;
  auto name = [&](std::size_t i) {
    std::string s = "robot " + std::to_string(robots[i].id);
    if (i < lines.size() && lines[i] > 0) s += " (line " + std::to_string(lines[i]) + ")";
    return s;
  };
  for (std::size_t i = 0; i < n; ++i) {
    cand.clear();
    grid.candidates(i, cand);
    for (const auto j : cand) {
      if (j <= i) continue;
      const double d = (pos[i] - pos[j]).norm();
      const double contact = robots[i].params.radius + robots[j].params.radius;
      if (d <= contact) {
        throw InputError(source + ": " + name(i) + " and " + name(j) + " overlap: they are " + num(d) +
                         " m apart, expected more than r_i + r_j = " + num(contact) + " m");
      }
    }
  }
}

Scenario parse_scenario(const std::string& yaml_text, const std::string& source) {
  Reader rd(source);
  const YAML::Node root = load_yaml(yaml_text, source);
  if (!root || root.IsNull()) throw InputError(source + ": empty scenario (expected curve, team, control, simulation)");
  rd.expect_map(root, "", {"name", "description", "curve", "team", "control", "simulation", "vehicle", "pipeline"});
  Scenario sc;
  sc.source = source;
  sc.name = std::filesystem::path(source).stem().string();
  if (root["name"]) {
    sc.name = rd.text(root["name"], "name");
    if (const std::string why = name_problem(sc.name); !why.empty()) rd.fail(root["name"], "name", why);
  } else if (const std::string why = name_problem(sc.name); !why.empty()) {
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
  check_run_length(rd, root["simulation"] ? root["simulation"] : root, sc);
  read_team(rd, root["team"], sc);
  validate(sc);
  return sc;
}

Scenario load_scenario_file(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a folder, expected a scenario file (YAML)");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the scenario file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_scenario(ss.str(), path);
}

const std::string& default_scenario_yaml() {
  static const std::string text = R"(# Built-in default: the paper's curve (Sec. 5.3) with six robots.
# R = 1.4 m (the Fig. 8 value) keeps the modulation continuous (R > 2 r~ + eps).
name: default
curve:
  preset: paper
team:
  augmented_radius: 0.6
  epsilon: 0.1
  defaults: {radius: 0.3, sensing_radius: 1.4}
  generate: {layout: ring, count: 6, radius: 2.2, center: [0, 0, -1.0], phase: 0.3}
control:
  v_max: 0.2
  saturation: clip
simulation:
  model: kinematic
  dt: 0.02
  duration: 60
  seed: 1
)";
  return text;
}

void write_yaml(std::ostream& os, const Scenario& sc) {
  YAML::Emitter out;
  out.SetDoublePrecision(17);
  out << YAML::BeginMap;
  out << YAML::Key << "name" << YAML::Value << sc.name;
  out << YAML::Key << "curve" << YAML::Value << YAML::BeginMap;
  if (!sc.curve_spec.preset.empty()) {
    out << YAML::Key << "preset" << YAML::Value << sc.curve_spec.preset;
    out << YAML::Key << "a" << YAML::Value << sc.curve_spec.paper.a;
    out << YAML::Key << "b" << YAML::Value << sc.curve_spec.paper.b;
    out << YAML::Key << "c" << YAML::Value << sc.curve_spec.paper.c;
    out << YAML::Key << "d" << YAML::Value << sc.curve_spec.paper.d;
    out << YAML::Key << "e" << YAML::Value << sc.curve_spec.paper.e;
  } else {
    out << YAML::Key << "alpha1" << YAML::Value << YAML::DoubleQuoted << sc.curve_spec.alpha1;
    out << YAML::Key << "phi" << YAML::Value << YAML::DoubleQuoted << sc.curve_spec.phi;
    out << YAML::Key << "sigma" << YAML::Value << sc.curve_spec.sigma;
  }
  if (sc.curve_spec.scale != 1.0) {
    out << YAML::Key << "scale" << YAML::Value << sc.curve_spec.scale;
  }
  out << YAML::EndMap;
  out << YAML::Key << "team" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "augmented_radius" << YAML::Value << sc.team.augmented_radius;
  out << YAML::Key << "epsilon" << YAML::Value << sc.team.epsilon;
  out << YAML::Key << "defaults" << YAML::Value << YAML::Flow << YAML::BeginMap << YAML::Key << "radius"
      << YAML::Value << sc.defaults.radius << YAML::Key << "sensing_radius" << YAML::Value
      << sc.defaults.sensing_radius << YAML::EndMap;
  // The robot list (a line per robot: 10^6 for a generated team) is written
  // directly below, in the emitter's own form (flow maps, numbers as %.17g):
  // the same bytes, 20x faster. A placeholder holds its place.
  static constexpr std::string_view kRobotsMark = "perimeter-robot-list-placeholder";
  out << YAML::Key << "robots" << YAML::Value;
  if (sc.robots.empty()) {
    out << YAML::BeginSeq << YAML::EndSeq;
  } else {
    out << std::string(kRobotsMark);
  }
  out << YAML::EndMap;
  out << YAML::Key << "control" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "v_max" << YAML::Value << sc.team.v_max;
  out << YAML::Key << "saturation" << YAML::Value << control::to_string(sc.team.saturation);
  out << YAML::Key << "priority_tolerance" << YAML::Value << sc.team.priority_tolerance;
  out << YAML::EndMap;
  out << YAML::Key << "simulation" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "model" << YAML::Value << std::string(config::to_string(sc.model));
  out << YAML::Key << "dt" << YAML::Value << sc.simulation.dt;
  out << YAML::Key << "duration" << YAML::Value << sc.simulation.duration;
  out << YAML::Key << "seed" << YAML::Value << sc.seed;
  out << YAML::Key << "convergence_tolerance" << YAML::Value << sc.simulation.convergence_tolerance;
  out << YAML::EndMap;
  if (sc.model == config::Model::quadrotor) {
    const auto& v = sc.vehicle;
    out << YAML::Key << "vehicle" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "preset" << YAML::Value << v.preset;
    out << YAML::Key << "mass" << YAML::Value << v.params.mass;
    out << YAML::Key << "arm" << YAML::Value << v.params.d;
    out << YAML::Key << "yaw_coefficient" << YAML::Value << v.params.c;
    out << YAML::Key << "tau_m" << YAML::Value << v.params.tau_m;
    out << YAML::Key << "f_max" << YAML::Value << v.params.f_max;
    out << YAML::Key << "drag" << YAML::Value << v.params.linear_drag;
    out << YAML::Key << "layout" << YAML::Value << (v.params.layout == dynamics::RotorLayout::plus ? "plus" : "x");
    out << YAML::Key << "k_q" << YAML::Value << v.gains.k_q;
    out << YAML::Key << "k_v" << YAML::Value << v.gains.k_v;
    out << YAML::Key << "k_R" << YAML::Value << v.gains.k_R;
    out << YAML::Key << "k_Omega" << YAML::Value << v.gains.k_Omega;
    out << YAML::EndMap;
    const auto& p = sc.pipeline;
    out << YAML::Key << "pipeline" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "physics_rate" << YAML::Value << p.physics_rate;
    out << YAML::Key << "mocap_rate" << YAML::Value << p.mocap_rate;
    out << YAML::Key << "mocap_noise" << YAML::Value << p.mocap_noise;
    out << YAML::Key << "mocap_latency" << YAML::Value << p.mocap_latency;
    out << YAML::Key << "control_rate" << YAML::Value << p.control_rate;
    out << YAML::Key << "radio_rate" << YAML::Value << p.radio_rate;
    out << YAML::Key << "radio_latency" << YAML::Value << p.radio_latency;
    out << YAML::Key << "radio_loss" << YAML::Value << p.radio_loss;
    out << YAML::Key << "seed" << YAML::Value << p.seed;
    out << YAML::Key << "acceleration_limit" << YAML::Value;
    if (p.acceleration_limit) out << *p.acceleration_limit; else out << "none";
    out << YAML::Key << "velocity_filter" << YAML::Value;
    if (p.velocity_filter) out << *p.velocity_filter; else out << "none";
    out << YAML::EndMap;
  }
  out << YAML::EndMap;
  const std::string text(out.c_str());
  if (sc.robots.empty()) {
    os << text << "\n";
    return;
  }
  const std::string mark = "\n  robots: " + std::string(kRobotsMark) + "\n";
  const std::size_t at = text.find(mark);
  if (at == std::string::npos) throw std::logic_error("to_yaml: robot list placeholder not found");
  os.write(text.data(), static_cast<std::streamsize>(at));
  // Streamed a block at a time: 10^6 robots never sit in memory as text.
  std::string list;
  list.reserve(1 << 20);
  list += "\n  robots:\n";
  char num[40];
  auto put = [&](double v) {  // as yaml-cpp's emitter with SetDoublePrecision(17): %.17g
    const auto r = std::to_chars(num, num + sizeof num, v, std::chars_format::general, 17);
    list.append(num, r.ptr);
  };
  for (const auto& r : sc.robots) {
    list += "    - {id: ";
    list += std::to_string(r.id);
    list += ", position: [";
    put(r.position.x());
    list += ", ";
    put(r.position.y());
    list += ", ";
    put(r.position.z());
    list += "], radius: ";
    put(r.params.radius);
    list += ", sensing_radius: ";
    put(r.params.sensing_radius);
    list += "}\n";
    if (list.size() > (1 << 20) - 256) {
      os.write(list.data(), static_cast<std::streamsize>(list.size()));
      list.clear();
    }
  }
  os.write(list.data(), static_cast<std::streamsize>(list.size()));
  const std::size_t rest = at + mark.size();
  os.write(text.data() + rest, static_cast<std::streamsize>(text.size() - rest));
  os << "\n";
}

std::string to_yaml(const Scenario& sc) {
  std::ostringstream os;
  write_yaml(os, sc);
  return os.str();
}

}  // namespace perimeter::io
