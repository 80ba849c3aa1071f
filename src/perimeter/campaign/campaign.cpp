// SPDX-License-Identifier: MIT
#include "perimeter/campaign/campaign.hpp"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <mutex>
#include <numbers>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>
#include <thread>

#include "perimeter/analysis/check.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/core/random.hpp"
#include "perimeter/io/yaml_reader.hpp"
#include "perimeter/sim/simulation.hpp"

namespace perimeter::campaign {

namespace {

// ---------------------------------------------------------------- numbers

// Shortest text that reads back to the same double.
std::string num(double v) {
  char b[64];
  const auto res = std::to_chars(b, b + sizeof b, v);
  return std::string(b, res.ptr);
}

// v rounded to 6 significant digits (drawn values are rounded before use, so
// that the scenario file states them exactly and briefly).
double round6(double v) {
  char b[64];
  const auto res = std::to_chars(b, b + sizeof b, v, std::chars_format::general, 6);
  double out = v;
  std::from_chars(b, res.ptr, out);
  return out;
}

std::string fixed(double v, int prec) {
  if (!std::isfinite(v)) return "";
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", prec, v);
  return b;
}

// A portable generator (core/random.hpp): the same draws on every platform.
// Its state is its last number, x <- splitmix64(x), not random::Stream's
// x <- x + gamma: kept so that a campaign seed gives the scenarios it gave.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() { return s_ = random::splitmix64(s_); }
  double uniform() { return random::unit_interval(next()); }  // [0, 1)
  double draw(const Range& r) { const double u = uniform(); return r.constant() ? r.lo : round6(r.lo + (r.hi - r.lo) * u); }
  long long draw_int(const Range& r) {
    const double u = uniform();
    const auto lo = static_cast<long long>(r.lo), hi = static_cast<long long>(r.hi);
    return lo + std::min(hi - lo, static_cast<long long>(u * static_cast<double>(hi - lo + 1)));
  }
  template <class T>
  std::size_t pick(const std::vector<T>& items) {  // by weight
    double total = 0.0;
    for (const auto& it : items) total += it.weight;
    double u = uniform() * total;
    for (std::size_t k = 0; k < items.size(); ++k) {
      if (u < items[k].weight) return k;
      u -= items[k].weight;
    }
    return items.size() - 1;
  }

 private:
  std::uint64_t s_;
};

// ---------------------------------------------------------------- families

struct ParamDef {
  const char* name;
  double def_lo, def_hi;
  bool integer;
};

struct FamilyDef {
  const char* kind;
  std::vector<ParamDef> params;
};

const std::vector<FamilyDef>& family_defs() {
  static const std::vector<FamilyDef> defs = {
      {"ellipse", {{"a", 4, 4, false}, {"b", 2.5, 2.5, false}, {"z", 2, 2, false}}},
      {"paper", {{"a", 0.3, 0.3, false}, {"b", 0.03, 0.03, false}, {"c", 0.3, 0.3, false},
                 {"d", -0.5, -0.5, false}, {"e", 1.0, 1.0, false}, {"scale", 1, 1, false}}},
      {"cassini", {{"c", 2, 2, false}, {"waist", 0.5, 0.5, false}, {"z", 2, 2, false}}},
      {"superellipse", {{"a", 3, 3, false}, {"b", 3, 3, false}, {"z", 2, 2, false}}},
      {"star", {{"R", 4, 4, false}, {"amplitude", 0.2, 0.2, false}, {"k", 4, 4, true}, {"z", 2, 2, false}}},
      {"tilted", {{"a", 4, 4, false}, {"b", 2.5, 2.5, false}, {"z", 2, 2, false},
                  {"tilt_x", -0.3, 0.3, false}, {"tilt_y", -0.3, 0.3, false}}},
  };
  return defs;
}

const FamilyDef* find_family(const std::string& kind) {
  for (const auto& f : family_defs())
    if (kind == f.kind) return &f;
  return nullptr;
}

// ---------------------------------------------------------------- reader

// The project's strict YAML reader (io/yaml_reader.hpp) with the campaign's
// ranges.
class Reader : public io::YamlReader {
 public:
  using io::YamlReader::YamlReader;

  // A number (a constant) or [lo, hi] with lo <= hi.
  Range range(const YAML::Node& node, const std::string& field, bool integer_values = false) const {
    Range r;
    if (node.IsSequence()) {
      if (node.size() != 2) fail(node, field, "expected a number or a range [lo, hi], got a list of " + std::to_string(node.size()) + " items");
      r.lo = number(node[0], field + "[0]");
      r.hi = number(node[1], field + "[1]");
      if (r.lo > r.hi) fail(node, field, "impossible range [" + num(r.lo) + ", " + num(r.hi) + "]: expected lo <= hi");
    } else if (node.IsScalar()) {
      r.lo = r.hi = number(node, field);
    } else {
      fail(node, field, "expected a number or a range [lo, hi], got " + kind(node));
    }
    if (integer_values && (r.lo != std::floor(r.lo) || r.hi != std::floor(r.hi)))
      fail(node, field, "expected integers");
    return r;
  }

  // A range inside (min, max) (strict when `open`) or [min, max].
  Range range_in(const YAML::Node& node, const std::string& field, double min, double max, bool open_min,
                 const std::string& what) const {
    const Range r = range(node, field);
    const bool lo_ok = open_min ? r.lo > min : r.lo >= min;
    if (!lo_ok || r.hi > max) fail(node, field, "expected " + what + ", got [" + num(r.lo) + ", " + num(r.hi) + "]");
    return r;
  }
};

Family read_family(const Reader& rd, const YAML::Node& node, const std::string& field) {
  if (!node.IsMap()) rd.fail(node, field, "expected a mapping {kind: ..., parameters}, got " + Reader::kind(node));
  if (!node["kind"]) rd.fail(node, field + ".kind", "missing (ellipse, paper, cassini, superellipse, star or tilted)");
  Family f;
  f.kind = rd.text(node["kind"], field + ".kind");
  const FamilyDef* def = find_family(f.kind);
  if (!def) rd.fail(node["kind"], field + ".kind", "unknown family '" + f.kind + "' (expected ellipse, paper, cassini, superellipse, star or tilted)");
  std::vector<std::string> allowed{"kind", "weight"};
  for (const auto& p : def->params) allowed.push_back(p.name);
  rd.expect_map(node, field, allowed);
  if (node["weight"]) {
    f.weight = rd.number(node["weight"], field + ".weight");
    if (!(f.weight > 0)) rd.fail(node["weight"], field + ".weight", "expected a number > 0");
  }
  for (const auto& p : def->params) {
    const std::string pf = field + "." + p.name;
    Range r{p.def_lo, p.def_hi};
    if (node[p.name]) r = rd.range(node[p.name], pf, p.integer);
    f.params[p.name] = r;
  }
  auto positive = [&](const char* name) {
    const Range& r = f.params[name];
    if (!(r.lo > 0)) rd.fail(node[name] ? node[name] : node, field + "." + name, "expected values > 0, got [" + num(r.lo) + ", " + num(r.hi) + "]");
  };
  if (f.kind == "ellipse" || f.kind == "tilted" || f.kind == "superellipse") {
    positive("a");
    positive("b");
  } else if (f.kind == "paper") {
    positive("a");
    positive("c");
    positive("scale");
    const Range& b = f.params["b"];
    const double bmax = 2.0 * std::sqrt(f.params["a"].lo * f.params["c"].lo);
    if (!(b.hi < bmax) || b.lo <= -bmax)
      rd.fail(node["b"] ? node["b"] : node, field + ".b",
              "impossible range: a x^4 - b x^2 y^2 + c y^4 = 1 is a closed curve only for |b| < 2 sqrt(a c) = " + num(bmax) +
                  " (at the smallest a and c)");
  } else if (f.kind == "cassini") {
    positive("c");
    positive("waist");
  } else if (f.kind == "star") {
    positive("R");
    const Range& a = f.params["amplitude"];
    if (!(a.lo >= 0 && a.hi < 1))
      rd.fail(node["amplitude"] ? node["amplitude"] : node, field + ".amplitude", "expected values in [0, 1), got [" + num(a.lo) + ", " + num(a.hi) + "]");
    const Range& k = f.params["k"];
    if (!(k.lo >= 2 && k.hi <= 32)) rd.fail(node["k"] ? node["k"] : node, field + ".k", "expected integers from 2 to 32");
  }
  return f;
}

StartKind read_start(const Reader& rd, const YAML::Node& node, const std::string& field) {
  if (!node.IsMap()) rd.fail(node, field, "expected a mapping {kind: random|ring|mirrored, ...}, got " + Reader::kind(node));
  if (!node["kind"]) rd.fail(node, field + ".kind", "missing (random, ring or mirrored)");
  StartKind s;
  s.kind = rd.text(node["kind"], field + ".kind");
  if (s.kind == "ring") {
    rd.expect_map(node, field, {"kind", "weight", "scale"});
  } else if (s.kind == "random" || s.kind == "mirrored") {
    rd.expect_map(node, field, {"kind", "weight", "band", "z_band"});
  } else {
    rd.fail(node["kind"], field + ".kind", "unknown start kind '" + s.kind + "' (expected random, ring or mirrored)");
  }
  if (node["weight"]) {
    s.weight = rd.number(node["weight"], field + ".weight");
    if (!(s.weight > 0)) rd.fail(node["weight"], field + ".weight", "expected a number > 0");
  }
  if (node["band"]) s.band = rd.range_in(node["band"], field + ".band", 0.0, 0.9, false, "fractions in [0, 0.9]");
  if (node["z_band"]) s.z_band = rd.range_in(node["z_band"], field + ".z_band", 0.0, 1e3, false, "values in [0, 1000] m");
  if (node["scale"]) s.scale = rd.range_in(node["scale"], field + ".scale", 0.1, 10.0, false, "values in [0.1, 10]");
  return s;
}

}  // namespace

CampaignSpec parse_campaign(const std::string& yaml_text, const std::string& source) {
  const Reader rd(source);
  const YAML::Node root = io::load_yaml(yaml_text, source);
  rd.expect_map(root, "", {"name", "seed", "scenarios", "families", "team", "starts", "control", "simulation", "check", "reproducers"});
  CampaignSpec s;
  s.source = source;
  if (root["name"]) s.name = rd.text(root["name"], "name");
  if (root["seed"]) {
    const long long v = rd.integer(root["seed"], "seed");
    if (v < 0) rd.fail(root["seed"], "seed", "expected an integer >= 0");
    s.seed = static_cast<std::uint64_t>(v);
  }
  if (root["scenarios"]) {
    const long long v = rd.integer(root["scenarios"], "scenarios");
    if (v < 1 || v > 10'000'000) rd.fail(root["scenarios"], "scenarios", "expected an integer from 1 to 10000000");
    s.scenarios = static_cast<std::size_t>(v);
  }
  if (!root["families"]) rd.fail(root, "families", "missing (a list of curve families: docs/campaign.md)");
  {
    const YAML::Node fl = root["families"];
    if (!fl.IsSequence() || fl.size() == 0) rd.fail(fl, "families", "expected a non-empty list of curve families, got " + Reader::kind(fl));
    for (std::size_t k = 0; k < fl.size(); ++k) s.families.push_back(read_family(rd, fl[k], "families[" + std::to_string(k) + "]"));
  }
  if (root["team"]) {
    const YAML::Node t = root["team"];
    rd.expect_map(t, "team", {"size_fraction", "min_robots", "max_robots", "radius", "augmented_factor", "epsilon", "sensing_factor"});
    if (t["size_fraction"]) s.size_fraction = rd.range_in(t["size_fraction"], "team.size_fraction", 0.0, 10.0, true, "fractions in (0, 10] of the capacity bound");
    if (t["min_robots"]) {
      const long long v = rd.integer(t["min_robots"], "team.min_robots");
      if (v < 2 || v > 10000) rd.fail(t["min_robots"], "team.min_robots", "expected an integer from 2 to 10000");
      s.min_robots = static_cast<int>(v);
    }
    if (t["max_robots"]) {
      const long long v = rd.integer(t["max_robots"], "team.max_robots");
      if (v < 2 || v > 10000) rd.fail(t["max_robots"], "team.max_robots", "expected an integer from 2 to 10000");
      s.max_robots = static_cast<int>(v);
    }
    if (s.max_robots < s.min_robots)
      rd.fail(t["max_robots"] ? t["max_robots"] : t, "team.max_robots", "impossible: max_robots " + std::to_string(s.max_robots) + " < min_robots " + std::to_string(s.min_robots));
    if (t["radius"]) s.radius = rd.range_in(t["radius"], "team.radius", 0.0, 100.0, true, "radii in (0, 100] m");
    if (t["augmented_factor"])
      s.augmented_factor = rd.range_in(t["augmented_factor"], "team.augmented_factor", 1.0, 10.0, false,
                                       "factors in [1, 10] (r~ = factor * 2 r; Def. 2 needs r~ >= r_i + max_j r_j)");
    if (t["epsilon"]) s.epsilon = rd.range_in(t["epsilon"], "team.epsilon", 0.0, 100.0, true, "values in (0, 100] m");
    if (t["sensing_factor"])
      s.sensing_factor = rd.range_in(t["sensing_factor"], "team.sensing_factor", 0.0, 100.0, true, "factors in (0, 100] (R = factor * (2 r~ + eps))");
  }
  if (root["starts"]) {
    const YAML::Node sl = root["starts"];
    if (!sl.IsSequence() || sl.size() == 0) rd.fail(sl, "starts", "expected a non-empty list of start kinds, got " + Reader::kind(sl));
    for (std::size_t k = 0; k < sl.size(); ++k) s.starts.push_back(read_start(rd, sl[k], "starts[" + std::to_string(k) + "]"));
  } else {
    s.starts.push_back(StartKind{"random"});
  }
  if (root["control"]) {
    const YAML::Node c = root["control"];
    rd.expect_map(c, "control", {"v_max", "saturation"});
    if (c["v_max"]) s.v_max = rd.range_in(c["v_max"], "control.v_max", 0.0, 1e3, true, "speeds in (0, 1000] m/s");
    if (c["saturation"]) {
      const YAML::Node n = c["saturation"];
      s.saturation.clear();
      if (n.IsSequence()) {
        if (n.size() == 0) rd.fail(n, "control.saturation", "expected clip, normalize or a list of them");
        for (std::size_t k = 0; k < n.size(); ++k) s.saturation.push_back(rd.text(n[k], "control.saturation[" + std::to_string(k) + "]"));
      } else {
        s.saturation.push_back(rd.text(n, "control.saturation"));
      }
      for (const auto& v : s.saturation) {
        control::Saturation mode;
        if (!control::parse_saturation(v, mode))
          rd.fail(n, "control.saturation", "unknown mode '" + v + "' (expected clip, normalize or scaled)");
      }
    }
  }
  if (root["simulation"]) {
    const YAML::Node m = root["simulation"];
    rd.expect_map(m, "simulation", {"dt", "duration"});
    if (m["dt"]) s.dt = rd.range_in(m["dt"], "simulation.dt", 0.0, 1.0, true, "steps in (0, 1] s");
    if (m["duration"]) s.duration = rd.range_in(m["duration"], "simulation.duration", 0.0, 1e5, true, "durations in (0, 100000] s");
    if (s.duration.hi / s.dt.lo > 1e7) rd.fail(m, "simulation", "duration / dt up to " + num(s.duration.hi / s.dt.lo) + " steps; expected at most 10^7 per scenario");
  }
  if (root["check"]) {
    const YAML::Node c = root["check"];
    rd.expect_map(c, "check", {"pairs"});
    if (c["pairs"]) {
      const long long v = rd.integer(c["pairs"], "check.pairs");
      if (v < 1 || v > 1'000'000) rd.fail(c["pairs"], "check.pairs", "expected an integer from 1 to 1000000");
      s.check_pairs = static_cast<std::size_t>(v);
    }
  }
  if (root["reproducers"]) {
    const YAML::Node c = root["reproducers"];
    rd.expect_map(c, "reproducers", {"max_runs"});
    if (c["max_runs"]) {
      const long long v = rd.integer(c["max_runs"], "reproducers.max_runs");
      if (v < 0 || v > 1000) rd.fail(c["max_runs"], "reproducers.max_runs", "expected an integer from 0 to 1000");
      s.reduce_runs = static_cast<int>(v);
    }
  }
  return s;
}

CampaignSpec load_campaign_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot read the campaign file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_campaign(ss.str(), path);
}

// ---------------------------------------------------------------- generation

namespace {

// Polar radius of Gamma in direction theta: the root of alpha1 along the ray
// (every family is star-shaped about the origin, alpha1 < 0 there).
double polar_radius(const curve::Curve& c, double theta) {
  const double cx = std::cos(theta), sy = std::sin(theta);
  auto f = [&](double s) { return c.alpha1().eval_grad(s * cx, s * sy).value; };
  double lo = 0.0, hi = 1.0;
  for (int k = 0; k < 40 && !(f(hi) > 0.0); ++k) { lo = hi; hi *= 2.0; }
  if (!(f(hi) > 0.0)) throw InputError("campaign: the curve does not close around the origin in direction " + num(theta));
  for (int k = 0; k < 100 && hi - lo > 1e-13 * hi; ++k) {
    const double m = 0.5 * (lo + hi);
    (f(m) > 0.0 ? hi : lo) = m;
  }
  return 0.5 * (lo + hi);
}

Vec3 on_curve(const curve::Curve& c, double x, double y) {
  return {x, y, c.phi().eval_grad(x, y).value / c.sigma()};  // eq. (2): alpha2 = 0
}

struct CurveText {
  std::string yaml;  ///< the `curve:` mapping, one line
  std::string params;
  bool symmetric = true;
};

CurveText curve_text(const Family& fam, Rng& rng) {
  std::map<std::string, double> v;
  const FamilyDef* def = find_family(fam.kind);
  CurveText out;
  for (const auto& p : def->params) {  // fixed order: the family's parameter list
    const Range& r = fam.params.at(p.name);
    v[p.name] = p.integer ? static_cast<double>(rng.draw_int(r)) : rng.draw(r);
    out.params += (out.params.empty() ? "" : ";") + std::string(p.name) + "=" + num(v[p.name]);
  }
  auto expr = [&](const std::string& a1, const std::string& phi) {
    out.yaml = "{alpha1: \"" + a1 + "\", phi: \"" + phi + "\", sigma: 1}";
  };
  if (fam.kind == "paper") {
    out.yaml = "{preset: paper, a: " + num(v["a"]) + ", b: " + num(v["b"]) + ", c: " + num(v["c"]) + ", d: " + num(v["d"]) +
               ", e: " + num(v["e"]) + ", scale: " + num(v["scale"]) + "}";
  } else if (fam.kind == "ellipse" || fam.kind == "tilted") {
    const double a = v["a"], b = v["b"], m = round6(std::sqrt(a * b) / 2.0);
    std::string phi = num(v["z"]);
    if (fam.kind == "tilted") {
      phi += " + " + num(v["tilt_x"]) + "*x + " + num(v["tilt_y"]) + "*y";
      out.symmetric = v["tilt_x"] == 0.0 && v["tilt_y"] == 0.0;
    }
    expr("(x^2/" + num(a * a) + " + y^2/" + num(b * b) + " - 1)*" + num(m), phi);
  } else if (fam.kind == "superellipse") {
    const double a = v["a"], b = v["b"], m = round6(std::sqrt(a * b) / 4.0);
    expr("(x^4/" + num(round6(a * a * a * a)) + " + y^4/" + num(round6(b * b * b * b)) + " - 1)*" + num(m), num(v["z"]));
  } else if (fam.kind == "cassini") {
    // ((x^2+y^2)^2 - 2c^2(x^2-y^2) - (a^4 - c^4))/k with a^2 = c^2 + w^2: the
    // waist at x = 0 is 2 w wide; k = 2.5 c^3 keeps |grad alpha1| of order 1.
    const double c = v["c"], w = v["waist"];
    const double c2 = round6(c * c), a2 = c2 + round6(w * w);
    const double a4c4 = round6(a2 * a2 - c2 * c2), k = round6(2.5 * c * c * c);
    expr("((x^2 + y^2)^2 - " + num(round6(2 * c2)) + "*(x^2 - y^2) - " + num(a4c4) + ")/" + num(k), num(v["z"]));
  } else if (fam.kind == "star") {
    const double R = v["R"], e = v["amplitude"];
    const int k = static_cast<int>(v["k"]);
    out.symmetric = k % 2 == 0;
    expr("(x^2 + y^2 - (" + num(R) + "*(1 + " + num(e) + "*cos(" + std::to_string(k) + "*atan2(y, x))))^2)/" + num(round6(2 * R)),
         num(v["z"]));
  }
  return out;
}

std::string fmt_index(std::size_t i) {
  char b[32];
  std::snprintf(b, sizeof b, "%05zu", i);
  return b;
}

}  // namespace

Generated generate(const CampaignSpec& spec, std::size_t index) {
  Generated g;
  g.index = index;
  g.seed = random::splitmix64(random::splitmix64(spec.seed) ^ (0xD1B54A32D192ED03ULL * (index + 1)));
  Rng rng(g.seed);
  // Draws in a fixed order, whatever the values.
  const Family& fam = spec.families[rng.pick(spec.families)];
  const StartKind& start = spec.starts[rng.pick(spec.starts)];
  const std::string saturation = spec.saturation[static_cast<std::size_t>(rng.uniform() * static_cast<double>(spec.saturation.size())) % spec.saturation.size()];
  const double r = rng.draw(spec.radius);
  const double aug = std::max(rng.draw(spec.augmented_factor) * 2.0 * r, 2.0 * r);
  const double raug = std::max(round6(aug), 2.0 * r);  // Def. 2: r~ >= r_i + max_j r_j
  const double eps = rng.draw(spec.epsilon);
  const double d1 = 2.0 * raug + eps;
  const double R = round6(rng.draw(spec.sensing_factor) * d1);
  const double v_max = rng.draw(spec.v_max);
  const double dt = rng.draw(spec.dt);
  const double duration = rng.draw(spec.duration);
  g.size_fraction = rng.draw(spec.size_fraction);
  const double band = rng.draw(start.band), z_band = rng.draw(start.z_band), ring_scale = rng.draw(start.scale);
  const double phase = rng.uniform();
  const CurveText ct = curve_text(fam, rng);
  g.family = fam.kind;
  g.params = ct.params;
  g.start = start.kind;
  g.symmetric = ct.symmetric;
  g.saturation = saturation;
  g.v_max = v_max;
  g.dt = dt;
  g.duration = duration;
  g.radius = r;
  g.augmented_radius = raug;
  g.epsilon = eps;
  g.sensing_radius = R;
  const std::uint64_t sim_seed = g.seed >> 33;

  auto scenario_yaml = [&](const std::vector<Vec3>& q) {
    std::ostringstream y;
    y << "# perimeter campaign " << spec.name << ", scenario " << index << " (family " << fam.kind << ": " << ct.params
      << "; start " << start.kind << ")\n";
    y << "name: campaign-" << fmt_index(index) << "\n";
    y << "curve: " << ct.yaml << "\n";
    y << "team:\n  augmented_radius: " << num(raug) << "\n  epsilon: " << num(eps) << "\n  defaults: {radius: " << num(r)
      << ", sensing_radius: " << num(R) << "}\n  robots:\n";
    for (std::size_t i = 0; i < q.size(); ++i)
      y << "    - {id: " << i << ", position: [" << num(q[i].x()) << ", " << num(q[i].y()) << ", " << num(q[i].z()) << "]}\n";
    y << "control: {v_max: " << num(v_max) << ", saturation: " << saturation << "}\n";
    y << "simulation: {model: kinematic, dt: " << num(dt) << ", duration: " << num(duration) << ", seed: " << sim_seed << "}\n";
    return y.str();
  };

  // The curve as the reader builds it (a probe team far from the origin: only
  // the curve is used).
  const io::Scenario probe = io::parse_scenario(scenario_yaml({Vec3(100, 100, 0)}), "campaign-" + fmt_index(index) + ".yaml");
  const curve::Curve& c = probe.curve;
  // Gamma traced in polar form, lifted to 3D: length and capacity.
  constexpr int kTrace = 1024;
  std::vector<Vec3> loop(kTrace);
  std::vector<double> arc(kTrace + 1, 0.0);
  for (int j = 0; j < kTrace; ++j) {
    const double th = 2.0 * std::numbers::pi * j / kTrace;
    const double s = polar_radius(c, th);
    loop[j] = on_curve(c, s * std::cos(th), s * std::sin(th));
  }
  for (int j = 0; j < kTrace; ++j) arc[j + 1] = arc[j] + (loop[(j + 1) % kTrace] - loop[j]).norm();
  const double L = arc[kTrace];
  g.capacity_probe = static_cast<int>(std::floor(L / d1));
  int n = static_cast<int>(std::lround(g.size_fraction * g.capacity_probe));
  n = std::clamp(n, spec.min_robots, spec.max_robots);
  if (start.kind == "mirrored") n = std::max(2, n - n % 2);
  g.planned = n;

  auto band_point = [&]() {
    const double th = 2.0 * std::numbers::pi * rng.uniform();
    const double s = polar_radius(c, th) * (1.0 + band * (2.0 * rng.uniform() - 1.0));
    Vec3 q = on_curve(c, s * std::cos(th), s * std::sin(th));
    q.z() += z_band * (2.0 * rng.uniform() - 1.0);
    return q;
  };
  const double sep = 1.02 * d1;  // Assumption 1 with a margin, as analysis::random_starts
  auto far_from = [](const std::vector<Vec3>& pts, const Vec3& q, double d) {
    for (const auto& p : pts)
      if ((p - q).norm() <= d) return false;
    return true;
  };

  std::vector<Vec3> q;
  for (; n >= (start.kind == "mirrored" ? 2 : 1); n -= (start.kind == "mirrored" ? 2 : 1)) {
    q.clear();
    bool placed = false;
    if (start.kind == "ring") {
      // Evenly by arc length along Gamma, from a random phase, then scaled radially.
      for (int i = 0; i < n; ++i) {
        const double target = L * (phase + static_cast<double>(i) / n);
        const double t = std::fmod(target, L);
        const auto it = std::upper_bound(arc.begin(), arc.end(), t);
        const int j = std::clamp(static_cast<int>(it - arc.begin()) - 1, 0, kTrace - 1);
        const double w = (t - arc[j]) / std::max(1e-300, arc[j + 1] - arc[j]);
        const Vec3 p = loop[j] + w * (loop[(j + 1) % kTrace] - loop[j]);
        const double th = std::atan2(p.y(), p.x());
        const double s = polar_radius(c, th) * ring_scale;
        q.push_back(on_curve(c, s * std::cos(th), s * std::sin(th)));
      }
      placed = true;
      for (std::size_t i = 0; i < q.size() && placed; ++i)  // bodies must not overlap (the reader refuses it)
        for (std::size_t j = i + 1; j < q.size() && placed; ++j) placed = (q[i] - q[j]).norm() > 2.0 * r * 1.001;
    } else {
      for (int attempt = 0; attempt < 5 && !placed; ++attempt) {
        q.clear();
        int tries = 0;
        while (static_cast<int>(q.size()) < n && tries < 400 * n) {
          ++tries;
          const Vec3 p = band_point();
          if (!far_from(q, p, sep)) continue;
          if (start.kind == "mirrored") {
            const Vec3 m(-p.x(), -p.y(), p.z());  // the half turn about the vertical axis through the centre
            if ((p - m).norm() <= sep || !far_from(q, m, sep)) continue;
            q.push_back(p);
            q.push_back(m);
          } else {
            q.push_back(p);
          }
        }
        placed = static_cast<int>(q.size()) == n;
      }
    }
    if (placed) break;
  }
  if (q.empty()) throw InputError("campaign scenario " + std::to_string(index) + ": no start could be placed");
  g.yaml = scenario_yaml(q);
  return g;
}

// ---------------------------------------------------------------- evaluation

std::string run_failure(const io::Scenario& sc, metrics::RunSummary* out) {
  sim::EngineOptions eo;
  eo.threads = 1;  // one scenario per thread: the campaign runs scenarios side by side
  sim::SwarmEngine engine(control::Controller(sc.curve, sc.team), sc.robots, eo);
  const metrics::RunSummary s = sim::run_engine(engine, sc.simulation, nullptr, 0);
  if (out) *out = s;
  if (s.collisions > 0) return "collision";
  if (!s.converged) return "no_convergence";
  return "";
}

namespace {

io::Scenario subset(const io::Scenario& sc, const std::vector<std::size_t>& keep) {
  io::Scenario out = sc;
  out.robots.clear();
  out.robot_lines.clear();
  for (const std::size_t k : keep) {
    out.robots.push_back(sc.robots[k]);  // ids kept: ties are broken by id
    out.robot_lines.push_back(0);
  }
  return out;
}

std::vector<std::size_t> reduce(const io::Scenario& sc, const std::string& failure, const metrics::RunSummary& s,
                                int budget) {
  std::vector<std::size_t> cur(sc.robots.size());
  for (std::size_t k = 0; k < cur.size(); ++k) cur[k] = k;
  int runs = 0;
  auto still_fails = [&](const std::vector<std::size_t>& keep) {
    if (runs >= budget) return false;
    ++runs;
    try {
      return run_failure(subset(sc, keep)) == failure;
    } catch (const InputError&) {
      return false;
    }
  };
  std::vector<std::size_t> involved;
  if (failure == "collision" && !s.collision_pairs.empty()) {
    const auto [a, b] = s.collision_pairs.front();
    const std::vector<std::size_t> pair{a, b};
    if (cur.size() > 2 && still_fails(pair)) return pair;
    std::set<std::size_t> all;
    for (const auto& [i, j] : s.collision_pairs) { all.insert(i); all.insert(j); }
    involved.assign(all.begin(), all.end());
    if (involved.size() > 2 && involved.size() < cur.size() && still_fails(involved)) cur = involved;
  }
  // Greedy: drop robots one at a time, those not involved in a collision first.
  std::vector<std::size_t> order;
  for (auto it = cur.rbegin(); it != cur.rend(); ++it)
    if (!std::binary_search(involved.begin(), involved.end(), *it)) order.push_back(*it);
  for (auto it = cur.rbegin(); it != cur.rend(); ++it)
    if (std::binary_search(involved.begin(), involved.end(), *it)) order.push_back(*it);
  const std::size_t floor_size = failure == "collision" ? 2 : 1;
  for (const std::size_t k : order) {
    if (cur.size() <= floor_size || runs >= budget) break;
    std::vector<std::size_t> keep;
    for (const std::size_t x : cur)
      if (x != k) keep.push_back(x);
    if (still_fails(keep)) cur = keep;
  }
  return cur;
}

}  // namespace

io::Scenario minimize(const io::Scenario& sc, const std::string& failure, const metrics::RunSummary& run, int budget) {
  return subset(sc, reduce(sc, failure, run, budget));
}

namespace {

std::string one_line(std::string s) {
  for (char& ch : s)
    if (ch == '\n' || ch == '\r' || ch == ',' || ch == '"') ch = ch == ',' ? ';' : ' ';
  return s;
}

}  // namespace

Row evaluate(const CampaignSpec& spec, const Generated& g, Reproducer* repro) {
  Row row;
  row.gen = g;
  const std::string source = "campaign-" + fmt_index(g.index) + ".yaml";
  io::Scenario sc;
  try {
    sc = io::parse_scenario(g.yaml, source);
  } catch (const InputError& e) {
    row.verdict = "error";
    row.error = one_line(e.what());
    return row;
  }
  row.robots = sc.robots.size();
  auto t0 = std::chrono::steady_clock::now();
  try {
    analysis::CheckOptions opt;
    opt.pairs = spec.check_pairs;
    opt.seed = sc.seed;
    const analysis::CheckReport rep = analysis::check_scenario(sc, opt);
    row.capacity_bound = rep.capacity_bound;
    row.convergence_bound = rep.capacity.bound;
    switch (rep.verdict()) {  // docs/check.md: holds (exit 0), holds with caveats (3), fails (1)
      case analysis::Verdict::holds: row.verdict = "holds"; break;
      case analysis::Verdict::caveats: row.verdict = "caveats"; break;
      case analysis::Verdict::fails: row.verdict = "fails"; break;
    }
    for (const auto& f : rep.findings) {
      if (f.status == analysis::Status::fail) row.fails += (row.fails.empty() ? "" : ";") + f.id();
      if (f.status == analysis::Status::fail && row.first_fail.empty()) row.first_fail = f.id();
      if (f.status == analysis::Status::warn && row.first_caveat.empty()) row.first_caveat = f.id();
    }
  } catch (const std::exception& e) {  // InputError, or anything check throws: this row's error, not the campaign's
    row.verdict = "error";
    row.error = one_line(std::string("check: ") + e.what());
  }
  auto t1 = std::chrono::steady_clock::now();
  row.check_seconds = std::chrono::duration<double>(t1 - t0).count();
  metrics::RunSummary s;
  try {
    row.failure = run_failure(sc, &s);
    row.collisions = s.collisions;
    row.min_clearance = s.min_clearance;
    row.min_distance = s.min_distance;
    row.converged = s.converged;
    row.deadlock = s.deadlock;
    row.convergence_time = s.converged_time ? *s.converged_time : -1.0;
    row.final_W = s.final_W;
  } catch (const std::exception& e) {  // e.g. a curve undefined where a robot flies (InputError)
    row.error = one_line(std::string("run: ") + e.what());
    row.failure.clear();
    row.sim_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t1).count();
    return row;
  }
  auto t2 = std::chrono::steady_clock::now();
  row.sim_seconds = std::chrono::duration<double>(t2 - t1).count();
  if (!row.accepted() || row.failure.empty()) {
    row.failure.clear();
    return row;
  }
  io::Scenario small = minimize(sc, row.failure, s, spec.reduce_runs);
  row.reduce_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t2).count();
  row.reproducer = "reproducers/" + fmt_index(g.index) + ".yaml";
  row.reproducer_robots = small.robots.size();
  if (repro) {
    repro->scenario = std::move(small);
    repro->scenario.name = "campaign-" + fmt_index(g.index) + "-reproducer";
    repro->failure = row.failure;
  }
  return row;
}

Result run_campaign(const CampaignSpec& spec, const RunOptions& opt) {
  Result res;
  res.spec = spec;
  const std::size_t n = opt.scenarios ? opt.scenarios : spec.scenarios;
  res.spec.scenarios = n;
  unsigned threads = opt.threads ? opt.threads : std::max(1u, std::thread::hardware_concurrency());
  threads = static_cast<unsigned>(std::min<std::size_t>(threads, std::max<std::size_t>(1, n)));
  res.threads = threads;
  res.planned = n;
  res.rows.resize(n);
  res.reproducers.resize(n);
  std::vector<char> finished(n, 0);
  std::size_t prefix = 0, last_checkpoint = 0;
  std::atomic<std::size_t> next{0};
  std::size_t done = 0;
  std::mutex mu;
  const auto t0 = std::chrono::steady_clock::now();
  auto work = [&] {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= n) return;
      Row row;
      Reproducer rp;
      try {
        const Generated g = generate(res.spec, i);
        row = evaluate(res.spec, g, &rp);
      } catch (const std::exception& e) {  // InputError from the generator, or anything unexpected: a row, not a crash
        row = Row{};
        row.gen.index = i;
        row.verdict = "error";
        row.error = one_line(e.what());
      }
      std::lock_guard<std::mutex> lock(mu);
      res.rows[i] = std::move(row);
      res.reproducers[i] = std::move(rp);
      finished[i] = 1;
      while (prefix < n && finished[prefix]) ++prefix;
      ++done;
      if (opt.progress) opt.progress(done, n);
      if (opt.checkpoint && opt.checkpoint_every && prefix < n && prefix >= last_checkpoint + opt.checkpoint_every) {
        last_checkpoint = prefix;
        Result part;
        part.spec = res.spec;
        part.planned = n;
        part.threads = threads;
        part.rows.assign(res.rows.begin(), res.rows.begin() + static_cast<std::ptrdiff_t>(prefix));
        part.reproducers.assign(res.reproducers.begin(), res.reproducers.begin() + static_cast<std::ptrdiff_t>(prefix));
        part.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
        opt.checkpoint(part);
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned t = 1; t < threads; ++t) pool.emplace_back(work);
  work();
  for (auto& t : pool) t.join();
  res.wall_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return res;
}

// ---------------------------------------------------------------- outputs

Interval wilson(std::size_t k, std::size_t n) {
  Interval iv;
  if (n == 0) return iv;
  const double z = 1.96, nn = static_cast<double>(n), p = static_cast<double>(k) / nn;
  const double den = 1.0 + z * z / nn;
  const double centre = (p + z * z / (2.0 * nn)) / den;
  const double half = z * std::sqrt(p * (1.0 - p) / nn + z * z / (4.0 * nn * nn)) / den;
  iv.p = p;
  iv.lo = std::max(0.0, centre - half);
  iv.hi = std::min(1.0, centre + half);
  return iv;
}

bool Row::accepted_without_simulation() const {
  if (accepted()) return true;
  if (verdict != "fails" || fails.empty()) return false;
  std::size_t b = 0;
  while (b <= fails.size()) {
    const std::size_t e = std::min(fails.find(';', b), fails.size());
    const std::string id = fails.substr(b, e - b);
    if (id != "theorem1.team" && id != "assumption3.pair_dynamics") return false;
    b = e + 1;
  }
  return true;
}

std::string table_csv(const Result& r) {
  std::ostringstream o;
  o << "index,seed,family,params,start,symmetric,saturation,v_max,dt,duration,radius,augmented_radius,epsilon,"
       "sensing_radius,size_fraction,robots,capacity_probe,capacity_bound,convergence_bound,verdict,first_fail,"
       "first_caveat,fails,collisions,min_clearance,min_distance,converged,deadlock,convergence_time,final_W,failure,reproducer,"
       "reproducer_robots,error\n";
  for (const Row& w : r.rows) {
    const bool ran = w.verdict != "error" || w.robots > 0;
    o << w.gen.index << "," << w.gen.seed << "," << w.gen.family << "," << w.gen.params << "," << w.gen.start << ","
      << (w.gen.symmetric ? 1 : 0) << "," << w.gen.saturation << "," << num(w.gen.v_max) << "," << num(w.gen.dt) << ","
      << num(w.gen.duration) << "," << num(w.gen.radius) << "," << num(w.gen.augmented_radius) << "," << num(w.gen.epsilon)
      << "," << num(w.gen.sensing_radius) << "," << num(w.gen.size_fraction) << "," << w.robots << "," << w.gen.capacity_probe << ","
      << w.capacity_bound << "," << w.convergence_bound << "," << w.verdict << "," << w.first_fail << ","
      << w.first_caveat << "," << w.fails << ",";
    if (ran && w.error.empty()) {
      o << w.collisions << "," << fixed(w.min_clearance, 9) << "," << fixed(w.min_distance, 9) << ","
        << (w.converged ? 1 : 0) << "," << (w.deadlock ? 1 : 0) << ","
        << (w.convergence_time >= 0 ? fixed(w.convergence_time, 9) : "") << "," << fixed(w.final_W, 9) << ",";
    } else {
      o << ",,,,,,,";
    }
    o << w.failure << "," << w.reproducer << "," << (w.reproducer.empty() ? "" : std::to_string(w.reproducer_robots)) << ","
      << w.error << "\n";
  }
  return o.str();
}

namespace {

struct Tally {
  std::size_t scenarios = 0, errors = 0, holds = 0, caveats = 0, fails = 0;
  std::size_t accepted_run = 0, accepted_collide = 0;
  std::size_t under_bound = 0, under_bound_converged = 0;  // accepted, N < capacity bound
  std::size_t rejected_run = 0, rejected_collide = 0, rejected_deadlock = 0, rejected_fail = 0, rejected_noconv = 0;
  std::size_t all_under = 0, all_under_converged = 0;      // any verdict, N < bound, no collision counted
  // Accepted by the assumptions alone (check's own simulations left out):
  // how often the analytic part of check alone would have let a failure through.
  std::size_t analytic_run = 0, analytic_collide = 0, analytic_noconv = 0;
  std::size_t reproducers = 0;
  std::map<std::string, std::size_t> reasons;

  void add(const Row& w) {
    ++scenarios;
    if (w.verdict == "error" || !w.error.empty()) { ++errors; return; }
    if (w.verdict == "holds") ++holds;
    if (w.verdict == "caveats") ++caveats;
    if (w.verdict == "fails") { ++fails; ++reasons[w.first_fail]; }
    const int bound = w.convergence_bound > 0 ? w.convergence_bound : w.capacity_bound;
    const bool under = static_cast<int>(w.robots) < bound;
    if (w.accepted_without_simulation()) {
      ++analytic_run;
      if (w.collisions > 0) ++analytic_collide;
      if (w.collisions > 0 || !w.converged) ++analytic_noconv;
    }
    if (under) { ++all_under; if (w.converged) ++all_under_converged; }
    if (w.accepted()) {
      ++accepted_run;
      if (w.collisions > 0) ++accepted_collide;
      if (under) { ++under_bound; if (w.converged) ++under_bound_converged; }
      if (!w.reproducer.empty()) ++reproducers;
    } else {
      ++rejected_run;
      if (w.collisions > 0) ++rejected_collide;
      if (w.deadlock) ++rejected_deadlock;
      if (w.collisions > 0 || w.deadlock) ++rejected_fail;
      if (w.collisions > 0 || !w.converged) ++rejected_noconv;
    }
  }
};

nlohmann::ordered_json rate_json(std::size_t k, std::size_t n) {
  const Interval iv = wilson(k, n);
  nlohmann::ordered_json j;
  j["k"] = k;
  j["n"] = n;
  j["rate"] = n ? iv.p : 0.0;
  j["ci95"] = {iv.lo, iv.hi};
  return j;
}

std::string rate_text(std::size_t k, std::size_t n) {
  if (n == 0) return "-/0 (no scenario)";
  const Interval iv = wilson(k, n);
  char b[128];
  std::snprintf(b, sizeof b, "%zu/%zu = %.2f%% [95%% CI %.2f%%, %.2f%%]", k, n, 100 * iv.p, 100 * iv.lo, 100 * iv.hi);
  return b;
}

template <class Key>
std::map<std::string, Tally> by(const Result& r, Key key) {
  std::map<std::string, Tally> m;
  for (const Row& w : r.rows) m[key(w)].add(w);
  return m;
}

std::string sat_of(const Row& w) { return w.gen.saturation.empty() ? "?" : w.gen.saturation; }

nlohmann::ordered_json tally_json(const Tally& t) {
  nlohmann::ordered_json j;
  j["scenarios"] = t.scenarios;
  j["errors"] = t.errors;
  j["verdicts"] = {{"holds", t.holds}, {"caveats", t.caveats}, {"fails", t.fails}};
  j["collisions_among_accepted"] = rate_json(t.accepted_collide, t.accepted_run);
  j["convergence_among_accepted_under_bound"] = rate_json(t.under_bound_converged, t.under_bound);
  j["rejected_that_collide_or_deadlock"] = rate_json(t.rejected_fail, t.rejected_run);
  return j;
}

}  // namespace

std::string summary_json(const Result& r) {
  Tally t;
  for (const Row& w : r.rows) t.add(w);
  nlohmann::ordered_json j;
  j["campaign"] = r.spec.name;
  j["source"] = r.spec.source;
  j["seed"] = r.spec.seed;
  j["scenarios"] = t.scenarios;
  j["complete"] = r.planned == 0 || r.rows.size() >= r.planned;  // false: a checkpoint of a campaign still running
  j["errors"] = t.errors;
  j["verdicts"] = {{"holds", t.holds}, {"caveats", t.caveats}, {"fails", t.fails}};
  j["accepted"] = t.accepted_run;
  j["collisions_among_accepted"] = rate_json(t.accepted_collide, t.accepted_run);
  j["convergence_among_accepted_under_bound"] = rate_json(t.under_bound_converged, t.under_bound);
  j["convergence_under_bound_any_verdict"] = rate_json(t.all_under_converged, t.all_under);
  j["rejected_that_collide_or_deadlock"] = rate_json(t.rejected_fail, t.rejected_run);
  j["rejected_that_collide"] = rate_json(t.rejected_collide, t.rejected_run);
  j["rejected_that_deadlock"] = rate_json(t.rejected_deadlock, t.rejected_run);
  j["rejected_that_collide_or_do_not_converge"] = rate_json(t.rejected_noconv, t.rejected_run);
  j["accepted_without_simulation"] = t.analytic_run;
  j["collisions_among_accepted_without_simulation"] = rate_json(t.analytic_collide, t.analytic_run);
  j["failures_among_accepted_without_simulation"] = rate_json(t.analytic_noconv, t.analytic_run);
  nlohmann::ordered_json reasons = nlohmann::ordered_json::object();
  for (const auto& [k, v] : t.reasons) reasons[k] = v;
  j["rejection_reasons"] = reasons;
  j["reproducers"] = t.reproducers;
  for (const auto& [name, key] : std::vector<std::pair<std::string, std::function<std::string(const Row&)>>>{
           {"by_family", [](const Row& w) { return w.gen.family; }},
           {"by_start", [](const Row& w) { return w.gen.start; }},
           {"by_saturation", [](const Row& w) { return sat_of(w); }}}) {
    nlohmann::ordered_json m = nlohmann::ordered_json::object();
    for (const auto& [k, v] : by(r, key)) m[k] = tally_json(v);
    j[name] = m;
  }
  return j.dump(2) + "\n";
}

std::string summary_text(const Result& r) {
  Tally t;
  for (const Row& w : r.rows) t.add(w);
  std::ostringstream o;
  o << "perimeter campaign: " << r.spec.name << " (" << r.spec.source << "), seed " << r.spec.seed << ", " << t.scenarios
    << " scenarios";
  if (r.planned > r.rows.size()) o << " (checkpoint: the first " << r.rows.size() << " of " << r.planned << ")";
  o << "\n";
  o << "  check verdicts   holds " << t.holds << ", holds with caveats " << t.caveats << ", fails " << t.fails;
  if (t.errors) o << ", errors " << t.errors;
  o << "\n";
  o << "  collisions among accepted                  " << rate_text(t.accepted_collide, t.accepted_run) << "\n";
  o << "  convergence among accepted, N < bound      " << rate_text(t.under_bound_converged, t.under_bound) << "\n";
  o << "  rejected that collide or deadlock when run " << rate_text(t.rejected_fail, t.rejected_run) << "\n";
  o << "    (collide " << rate_text(t.rejected_collide, t.rejected_run) << "; deadlock "
    << rate_text(t.rejected_deadlock, t.rejected_run) << ")\n";
  o << "  rejected that collide or do not converge   " << rate_text(t.rejected_noconv, t.rejected_run) << "\n";
  o << "  accepted by the assumptions alone (without check's simulations): " << t.analytic_run << "\n";
  o << "    of them collide                          " << rate_text(t.analytic_collide, t.analytic_run) << "\n";
  o << "    of them collide or do not converge       " << rate_text(t.analytic_noconv, t.analytic_run) << "\n";
  if (!t.reasons.empty()) {
    o << "  rejections by first failing check:";
    for (const auto& [k, v] : t.reasons) o << " " << k << " " << v << ";";
    o << "\n";
  }
  o << "  reproducers written: " << t.reproducers << "\n";
  char b[256];
  for (const auto& [title, key] : std::vector<std::pair<std::string, std::function<std::string(const Row&)>>>{
           {"family", [](const Row& w) { return w.gen.family; }},
           {"start", [](const Row& w) { return w.gen.start; }},
           {"saturation", [](const Row& w) { return sat_of(w); }}}) {
    std::snprintf(b, sizeof b, "  %-13s %6s %8s %9s %20s %22s %20s\n", ("by " + title).c_str(), "runs", "accepted",
                  "collided", "accepted collisions", "converged (acc, N<bd)", "rejected coll/dead");
    o << b;
    for (const auto& [k, v] : by(r, key)) {
      std::size_t collided = 0;
      for (const Row& w : r.rows)
        if (key(w) == k && w.collisions > 0) ++collided;
      auto pct = [](std::size_t a, std::size_t n) { return n ? fixed(100.0 * static_cast<double>(a) / static_cast<double>(n), 3) + "%" : std::string("-"); };
      std::snprintf(b, sizeof b, "  %-13s %6zu %8zu %9zu %20s %22s %20s\n", k.c_str(), v.scenarios, v.accepted_run, collided,
                    (std::to_string(v.accepted_collide) + "/" + std::to_string(v.accepted_run)).c_str(),
                    (std::to_string(v.under_bound_converged) + "/" + std::to_string(v.under_bound) + " " + pct(v.under_bound_converged, v.under_bound)).c_str(),
                    (std::to_string(v.rejected_fail) + "/" + std::to_string(v.rejected_run)).c_str());
      o << b;
    }
  }
  return o.str();
}

void write_outputs(const Result& r, const std::filesystem::path& dir, bool scenario_files) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir / "reproducers", ec);
  if (ec) throw InputError(dir.string() + ": cannot create the output folder: " + ec.message());
  // Stale reproducers of an earlier campaign in the same folder would be misread.
  for (const auto& e : fs::directory_iterator(dir / "reproducers"))
    if (e.path().extension() == ".yaml") fs::remove(e.path(), ec);
  auto write = [&](const fs::path& p, const std::string& text) {
    const fs::path tmp = p.string() + ".tmp";
    {
      std::ofstream f(tmp, std::ios::binary);
      if (!f) throw InputError(p.string() + ": cannot write");
      f << text;
      if (!f) throw InputError(p.string() + ": write failed");
    }
    fs::rename(tmp, p);
  };
  for (std::size_t i = 0; i < r.rows.size(); ++i) {
    const Row& w = r.rows[i];
    if (w.reproducer.empty()) continue;
    const Reproducer& rp = r.reproducers[i];
    std::ostringstream y;
    y << "# perimeter campaign " << r.spec.name << ", scenario " << w.gen.index << " (seed " << w.gen.seed << ", family "
      << w.gen.family << ": " << w.gen.params << "; start " << w.gen.start << ")\n";
    y << "# check: " << w.verdict << (w.first_caveat.empty() ? "" : " (first caveat: " + w.first_caveat + ")")
      << "; the run: " << w.failure << " (collisions " << w.collisions << ", min clearance " << fixed(w.min_clearance, 6)
      << " m, converged " << (w.converged ? "yes" : "no") << ", deadlock " << (w.deadlock ? "yes" : "no") << ")\n";
    y << "# reduced from " << w.robots << " to " << w.reproducer_robots << " robots that still give the " << w.failure << "\n";
    io::write_yaml(y, rp.scenario);
    write(dir / w.reproducer, y.str());
  }
  if (scenario_files) {
    fs::create_directories(dir / "scenarios", ec);
    if (ec) throw InputError((dir / "scenarios").string() + ": cannot create: " + ec.message());
    for (const Row& w : r.rows)
      if (!w.gen.yaml.empty()) write(dir / "scenarios" / (fmt_index(w.gen.index) + ".yaml"), w.gen.yaml);
  }
  write(dir / "campaign.csv", table_csv(r));
  {
    std::ostringstream o;
    o << "index,check_seconds,sim_seconds,reduce_seconds\n";
    for (const Row& w : r.rows)
      o << w.gen.index << "," << fixed(w.check_seconds, 6) << "," << fixed(w.sim_seconds, 6) << "," << fixed(w.reduce_seconds, 6) << "\n";
    write(dir / "timing.csv", o.str());
    double c = 0, s = 0, d = 0;
    for (const Row& w : r.rows) { c += w.check_seconds; s += w.sim_seconds; d += w.reduce_seconds; }
    nlohmann::ordered_json j;
    j["threads"] = r.threads;
    j["scenarios"] = r.rows.size();
    j["wall_seconds"] = r.wall_seconds;
    j["scenarios_per_second"] = r.wall_seconds > 0 ? static_cast<double>(r.rows.size()) / r.wall_seconds : 0.0;
    j["check_seconds"] = c;
    j["sim_seconds"] = s;
    j["reduce_seconds"] = d;
    write(dir / "timing.json", j.dump(2) + "\n");
  }
  write(dir / "summary.txt", summary_text(r));
  write(dir / "summary.json", summary_json(r));  // last: its presence means the folder is complete
}

}  // namespace perimeter::campaign
