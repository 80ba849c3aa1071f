// SPDX-License-Identifier: MIT
// The campaign file (campaigns/*.yaml): families, team, starts, control,
// simulation, check; every key and range checked with file:line:field.
#include "perimeter/campaign/campaign.hpp"
#include "perimeter/campaign/campaign_internal.hpp"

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

using namespace detail;  // numbers, Rng, families

namespace detail {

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

}  // namespace detail

namespace {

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

}  // namespace perimeter::campaign
