// SPDX-License-Identifier: MIT
// The scenario's `flight:` section (docs/flying.md): read strictly, checked
// against the team (the flight plan), written back only when given.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/curve_sampling.hpp"
#include "perimeter/io/scenario_fields.hpp"
#include "perimeter/io/scenario_internal.hpp"
#include "perimeter/io/scenario_sink.hpp"

namespace perimeter::io::scenario_detail {

namespace {

std::vector<std::pair<double, double>> xy_list(const YamlReader& rd, const YAML::Node& node, const std::string& field) {
  if (!node.IsSequence()) rd.fail(node, field, "expected a list of [x, y] pairs, got " + YamlReader::kind(node));
  std::vector<std::pair<double, double>> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node p = node[i];
    const std::string f = field + "[" + std::to_string(i) + "]";
    if (!p.IsSequence() || p.size() != 2) rd.fail(p, f, "expected [x, y] (two numbers [m]), got " + YamlReader::kind(p));
    out.emplace_back(rd.number(p[0], f), rd.number(p[1], f));
  }
  return out;
}

// The fence's shape; its scalar fields (margin, lookahead) are read from the
// field list once it is in the scenario.
config::Geofence read_geofence(const YamlReader& rd, const YAML::Node& node) {
  std::vector<std::string> allowed = {"box", "polygon", "floor", "ceiling"};  // the shape, then the field list
  for (std::string& k : scenario_fields::keys(scenario_fields::section("flight.geofence"))) allowed.push_back(std::move(k));
  rd.expect_map(node, "flight.geofence", allowed);
  config::Geofence g;
  if (node["box"] && node["polygon"]) rd.fail(node, "flight.geofence", "give either 'box' or 'polygon', not both");
  if (node["box"]) {
    const YAML::Node b = node["box"];
    rd.expect_map(b, "flight.geofence.box", {"min", "max"});
    if (!b["min"] || !b["max"]) rd.fail(b, "flight.geofence.box", "expected min: [x, y, z] and max: [x, y, z]");
    const Vec3 lo = rd.vec3(b["min"], "flight.geofence.box.min");
    const Vec3 hi = rd.vec3(b["max"], "flight.geofence.box.max");
    if (!(lo.array() < hi.array()).all()) rd.fail(b, "flight.geofence.box", "expected min < max on every axis");
    if (node["floor"] || node["ceiling"]) rd.fail(node, "flight.geofence", "a box has its floor and ceiling in min and max");
    g.polygon = {{lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}};
    g.floor = lo.z();
    g.ceiling = hi.z();
  } else if (node["polygon"]) {
    g.polygon = xy_list(rd, node["polygon"], "flight.geofence.polygon");
    if (!node["floor"] || !node["ceiling"]) rd.fail(node, "flight.geofence", "a polygon needs floor: and ceiling: [m]");
    g.floor = rd.number(node["floor"], "flight.geofence.floor");
    g.ceiling = rd.number(node["ceiling"], "flight.geofence.ceiling");
  } else {
    rd.fail(node, "flight.geofence", "expected box: {min, max} or polygon: [[x, y], ...] with floor and ceiling");
  }
  return g;
}

}  // namespace

void read_flight(const YamlReader& rd, const YAML::Node& node, Scenario& sc) {
  if (!node) return;
  config::FlightConfig& f = sc.flight;
  f.enabled = true;
  scenario_fields::read_section(rd, node, "flight", sc, {"pads", "geofence", "failsafe"});
  if (node["pads"]) f.pads = xy_list(rd, node["pads"], "flight.pads");
  if (const YAML::Node g = node["geofence"]) {
    f.geofence = read_geofence(rd, g);
    scenario_fields::read(rd, g, scenario_fields::section("flight.geofence"), sc);
  }
  if (const YAML::Node fs = node["failsafe"]) {
    scenario_fields::read_section(rd, fs, "flight.failsafe", sc);
  }
}

void validate_flight(const YamlReader& rd, const YAML::Node& node, Scenario& sc) {
  if (!sc.flight.enabled) return;
  try {
    sc.flight.validate(sc.robots.size());
  } catch (const InputError& e) {
    throw InputError(rd.where(node) + e.what());
  }
  if (const std::string why = sc.flight.plan_problem(sc.robots); !why.empty()) throw InputError(rd.where(node) + why);
  // The curve itself: a robot circulating where Gamma leaves the fence will
  // be stopped there (hold, then land): worth a warning, not an error.
  if (sc.flight.geofence) {
    const config::Geofence& g = *sc.flight.geofence;
    curve::GammaSamplingParams p;
    double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
    for (const auto& [x, y] : g.polygon) {
      x0 = std::min(x0, x), x1 = std::max(x1, x), y0 = std::min(y0, y), y1 = std::max(y1, y);
    }
    const double pad = 0.5 * std::max(x1 - x0, y1 - y0);
    p.box = {x0 - pad, x1 + pad, y0 - pad, y1 + pad};
    std::size_t total = 0, out = 0;
    for (const auto& loop : curve::sample_gamma(sc.curve, p)) {
      for (const auto& q : loop.points) {
        ++total;
        out += !g.allows(q);
      }
    }
    if (total == 0) {
      sc.warnings.push_back("flight.geofence: no point of the curve found near the fence");
    } else if (out > 0) {
      sc.warnings.push_back("flight.geofence: " + std::to_string(out) + " of " + std::to_string(total) +
                            " sampled points of the curve lie outside the fence (with its margin " + num(g.margin) +
                            " m): robots circulating there will hold and land");
    }
  }
}

void write_flight(ScenarioSink& out, const Scenario& sc, WriteStyle style, const Scenario& defaults) {
  const config::FlightConfig& f = sc.flight;
  if (!f.enabled) return;  // default scenarios keep their bytes
  out.key("flight");
  out.begin_map();
  scenario_fields::write(out, scenario_fields::section("flight"), sc, style, defaults);
  auto xy = [&](const std::vector<std::pair<double, double>>& v) {
    out.begin_seq();
    for (const auto& [x, y] : v) {
      out.begin_seq(true);
      out.real(x);
      out.real(y);
      out.end_seq();
    }
    out.end_seq();
  };
  if (!f.pads.empty()) {
    out.key("pads");
    xy(f.pads);
  }
  if (f.geofence) {
    const config::Geofence& g = *f.geofence;
    out.key("geofence");
    out.begin_map();
    out.key("polygon");
    xy(g.polygon);
    out.key("floor");
    out.real(g.floor);
    out.key("ceiling");
    out.real(g.ceiling);
    scenario_fields::write(out, scenario_fields::section("flight.geofence"), sc, style, defaults);
    out.end_map();
  }
  const auto& failsafe = scenario_fields::section("flight.failsafe");
  if (scenario_fields::written(failsafe, sc, style, defaults)) {
    out.key("failsafe");
    out.begin_map();
    scenario_fields::write(out, failsafe, sc, style, defaults);
    out.end_map();
  }
  out.end_map();
}

}  // namespace perimeter::io::scenario_detail
