// SPDX-License-Identifier: MIT
// The scenario's `flight:` section (docs/flying.md): read strictly, checked
// against the team (the flight plan), written back only when given.
#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/curve_sampling.hpp"
#include "perimeter/io/scenario_internal.hpp"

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

config::Geofence read_geofence(const YamlReader& rd, const YAML::Node& node) {
  rd.expect_map(node, "flight.geofence", {"box", "polygon", "floor", "ceiling", "margin", "lookahead"});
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
  if (node["margin"]) g.margin = rd.number(node["margin"], "flight.geofence.margin");
  if (node["lookahead"]) g.lookahead = rd.number(node["lookahead"], "flight.geofence.lookahead");
  return g;
}

}  // namespace

void read_flight(const YamlReader& rd, const YAML::Node& node, Scenario& sc) {
  if (!node) return;
  config::FlightConfig& f = sc.flight;
  f.enabled = true;
  rd.expect_map(node, "flight", {"ground", "takeoff_height", "takeoff_speed", "land_speed", "goto_speed", "arrive_tolerance",
                                  "clearance", "goto", "pads", "geofence", "failsafe"});
  const std::pair<const char*, double*> numbers[] = {
      {"ground", &f.ground},           {"takeoff_height", &f.takeoff_height}, {"takeoff_speed", &f.takeoff_speed},
      {"land_speed", &f.land_speed},   {"goto_speed", &f.goto_speed},         {"arrive_tolerance", &f.arrive_tolerance},
      {"clearance", &f.clearance}};
  for (const auto& [key, dst] : numbers) {
    if (node[key]) *dst = rd.number(node[key], std::string("flight.") + key);
  }
  if (node["goto"]) {
    const std::string m = rd.text(node["goto"], "flight.goto");
    if (m != "sequential") rd.fail(node["goto"], "flight.goto", "unknown mode '" + m + "' (expected sequential)");
  }
  if (node["pads"]) f.pads = xy_list(rd, node["pads"], "flight.pads");
  if (node["geofence"]) f.geofence = read_geofence(rd, node["geofence"]);
  if (const YAML::Node fs = node["failsafe"]) {
    rd.expect_map(fs, "flight.failsafe", {"pose_timeout", "neighbour_timeout", "operator_timeout", "hover_time",
                                           "stop_hover_time", "future_stamp", "stale_stamp"});
    config::FailsafeConfig& c = f.failsafe;
    const std::pair<const char*, double*> times[] = {
        {"pose_timeout", &c.pose_timeout}, {"neighbour_timeout", &c.neighbour_timeout}, {"operator_timeout", &c.operator_timeout},
        {"hover_time", &c.hover_time},     {"stop_hover_time", &c.stop_hover_time},     {"future_stamp", &c.future_stamp},
        {"stale_stamp", &c.stale_stamp}};
    for (const auto& [key, dst] : times) {
      if (fs[key]) *dst = rd.number(fs[key], std::string("flight.failsafe.") + key);
    }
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

void write_flight(YAML::Emitter& out, const Scenario& sc) {
  const config::FlightConfig& f = sc.flight;
  if (!f.enabled) return;  // default scenarios keep their bytes
  out << YAML::Key << "flight" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "ground" << YAML::Value << f.ground;
  out << YAML::Key << "takeoff_height" << YAML::Value << f.takeoff_height;
  out << YAML::Key << "takeoff_speed" << YAML::Value << f.takeoff_speed;
  out << YAML::Key << "land_speed" << YAML::Value << f.land_speed;
  out << YAML::Key << "goto_speed" << YAML::Value << f.goto_speed;
  out << YAML::Key << "arrive_tolerance" << YAML::Value << f.arrive_tolerance;
  out << YAML::Key << "clearance" << YAML::Value << f.clearance;
  out << YAML::Key << "goto" << YAML::Value << "sequential";
  auto xy = [&](const std::vector<std::pair<double, double>>& v) {
    out << YAML::BeginSeq;
    for (const auto& [x, y] : v) out << YAML::Flow << YAML::BeginSeq << x << y << YAML::EndSeq;
    out << YAML::EndSeq;
  };
  if (!f.pads.empty()) {
    out << YAML::Key << "pads" << YAML::Value;
    xy(f.pads);
  }
  if (f.geofence) {
    const config::Geofence& g = *f.geofence;
    out << YAML::Key << "geofence" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "polygon" << YAML::Value;
    xy(g.polygon);
    out << YAML::Key << "floor" << YAML::Value << g.floor;
    out << YAML::Key << "ceiling" << YAML::Value << g.ceiling;
    out << YAML::Key << "margin" << YAML::Value << g.margin;
    out << YAML::Key << "lookahead" << YAML::Value << g.lookahead;
    out << YAML::EndMap;
  }
  const config::FailsafeConfig& c = f.failsafe;
  out << YAML::Key << "failsafe" << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "pose_timeout" << YAML::Value << c.pose_timeout;
  out << YAML::Key << "neighbour_timeout" << YAML::Value << c.neighbour_timeout;
  out << YAML::Key << "operator_timeout" << YAML::Value << c.operator_timeout;
  out << YAML::Key << "hover_time" << YAML::Value << c.hover_time;
  out << YAML::Key << "stop_hover_time" << YAML::Value << c.stop_hover_time;
  out << YAML::Key << "future_stamp" << YAML::Value << c.future_stamp;
  out << YAML::Key << "stale_stamp" << YAML::Value << c.stale_stamp;
  out << YAML::EndMap;
  out << YAML::EndMap;
}

}  // namespace perimeter::io::scenario_detail
