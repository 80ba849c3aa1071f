// SPDX-License-Identifier: MIT
// `team:` of a scenario: the robots listed, the `generate` blocks (their
// keys; the layouts themselves are in team_layout.cpp), the count limit
// checked before any block is expanded, unique ids.
#include <algorithm>
#include <filesystem>
#include <map>
#include <set>
#include <sstream>
#include <unordered_map>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/io/scenario_fields.hpp"
#include "perimeter/io/scenario_internal.hpp"
#include "perimeter/io/team_file.hpp"
#include "perimeter/io/team_layout.hpp"

namespace perimeter::io::scenario_detail {

namespace {

using Reader = YamlReader;

struct RobotEntry {
  config::RobotSpec spec;
  int line = 0;
};

void read_robot_params(const Reader& rd, const YAML::Node& node, const std::string& field,
                       const char* radius_key, control::RobotParams& p) {
  if (node[radius_key]) p.radius = rd.positive(node[radius_key], field + "." + radius_key);
  if (node["sensing_radius"]) p.sensing_radius = rd.positive(node["sensing_radius"], field + ".sensing_radius");
}

bool is_file_block(const YAML::Node& g) {
  return g.IsMap() && g["layout"] && g["layout"].IsScalar() && g["layout"].Scalar() == "file";
}

/// `layout: file`'s file: `path` relative to the scenario file's folder
/// (team_file.hpp), at most `limit` robots.
TeamFile read_file_block(const Reader& rd, const YAML::Node& g, const std::string& field, std::size_t limit) {
  rd.expect_map(g, field, {"layout", "path", "count", "body_radius", "sensing_radius", "first_id"});
  if (!g["path"]) rd.fail(g, field + ".path", "missing (a .csv or .npy file of robot positions)");
  const std::string given = rd.text(g["path"], field + ".path");
  std::filesystem::path path(given);
  if (path.is_relative()) path = std::filesystem::path(rd.source()).parent_path() / path;
  try {
    return read_team_file(path.string(), limit);
  } catch (const InputError& e) {
    rd.fail(g["path"], field + ".path", e.what());
  }
  return {};  // not reached: fail() throws
}

/// The robots of a `layout: file` block (read beforehand, so that the
/// team's size is known before anything else is expanded).
void generate_from_file(const Reader& rd, const YAML::Node& g, const std::string& field, const Scenario& sc,
                        const TeamFile& file, int& next_id, std::vector<RobotEntry>& out) {
  control::RobotParams params = sc.defaults;
  read_robot_params(rd, g, field, "body_radius", params);
  if (g["count"]) {
    const long long c = rd.integer(g["count"], field + ".count");
    if (c != static_cast<long long>(file.positions.size())) {
      rd.fail(g["count"], field + ".count",
              "the file holds " + std::to_string(file.positions.size()) + " robots, not " + std::to_string(c));
    }
  }
  if (g["first_id"]) {
    if (!file.ids.empty()) rd.fail(g["first_id"], field + ".first_id", "not used: the file has an id column");
    const long long f = rd.integer(g["first_id"], field + ".first_id");
    if (f < 0 || f > 2'000'000'000) rd.fail(g["first_id"], field + ".first_id", "expected an integer from 0 to 2000000000");
    next_id = static_cast<int>(f);
  }
  out.reserve(out.size() + file.positions.size());
  for (std::size_t k = 0; k < file.positions.size(); ++k) {
    RobotEntry e;
    e.spec.id = file.ids.empty() ? next_id++ : static_cast<int>(file.ids[k]);
    e.spec.position = file.positions[k];
    e.spec.params = params;
    if (!file.radius.empty()) e.spec.params.radius = file.radius[k];
    if (!file.sensing_radius.empty()) e.spec.params.sensing_radius = file.sensing_radius[k];
    e.line = 0;
    out.push_back(e);
  }
  if (!file.ids.empty()) {
    for (const long long id : file.ids) next_id = std::max(next_id, static_cast<int>(id) + 1);
  }
}

void generate(const Reader& rd, const YAML::Node& g, const std::string& field, const Scenario& sc,
              int& next_id, std::vector<RobotEntry>& out) {
  rd.expect_map(g, field, {"layout", "count", "seed", "center", "radius", "spacing", "columns",
                           "phase", "z_range", "min_separation", "body_radius", "sensing_radius",
                           "first_id", "jitter", "box"});
  if (!g["layout"]) rd.fail(g, field + ".layout", "missing (expected ring, grid, random, on_curve, cloud or file)");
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
      const curve::ArcLength loop = trace_longest_loop(sc.curve, has_box ? &box : nullptr);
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
              "unknown layout '" + layout + "' (expected ring, grid, random, on_curve, cloud or file)");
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

}  // namespace

void read_team(const YamlReader& rd, const YAML::Node& node, Scenario& sc) {
  scenario_fields::read_section(rd, node, "team", sc, {"defaults", "robots", "generate"});  // augmented_radius is required
  if (const YAML::Node d = node["defaults"]) scenario_fields::read_section(rd, d, "team.defaults", sc);
  // The team's size from the counts, before any block is expanded: eight
  // blocks of 10^7 are refused here, not after 8 10^7 robots are made. A
  // `layout: file` block is read here, never past the robots still allowed.
  std::map<std::size_t, TeamFile> files;  // by block index
  {
    double total = 0.0;
    const YAML::Node list = node["robots"], gen = node["generate"];
    if (list && list.IsSequence()) total += static_cast<double>(list.size());
    std::string parts = list && list.IsSequence() ? std::to_string(list.size()) + " listed" : std::string();
    std::size_t block = 0;
    auto add = [&](const YAML::Node& g, const std::string& field) {
      const std::size_t k = block++;
      if (is_file_block(g)) {
        const std::size_t left = total >= static_cast<double>(kMaxRobots) ? 0 : kMaxRobots - static_cast<std::size_t>(total);
        TeamFile f = read_file_block(rd, g, field, left);
        total += static_cast<double>(f.positions.size());
        parts += (parts.empty() ? "" : " + ") + std::to_string(f.positions.size());
        files.emplace(k, std::move(f));
        return;
      }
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
    auto expand = [&](std::size_t k, const YAML::Node& g, const std::string& field) {
      if (const auto f = files.find(k); f != files.end()) {
        generate_from_file(rd, g, field, sc, f->second, next_id, entries);
      } else {
        generate(rd, g, field, sc, next_id, entries);
      }
    };
    if (gen.IsSequence()) {
      for (std::size_t k = 0; k < gen.size(); ++k) expand(k, gen[k], "team.generate[" + std::to_string(k) + "]");
    } else {
      expand(0, gen, "team.generate");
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

}  // namespace perimeter::io::scenario_detail
