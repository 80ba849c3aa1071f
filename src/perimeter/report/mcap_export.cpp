// SPDX-License-Identifier: MIT
#include "perimeter/report/mcap_export.hpp"

#include <cmath>
#include <limits>
#include <unordered_map>

#include "perimeter/core/format.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/io/run_folder.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/report/curve_trace.hpp"
#include "perimeter/report/mcap_writer.hpp"
#include "perimeter/report/plot_data.hpp"

namespace perimeter::report {

namespace {

// A compact JSON Schema of foxglove.SceneUpdate with the fields Foxglove
// requires (the names and types of Foxglove's own schema, which the MCAP
// test checks these against).
const char* kSceneUpdateSchema = R"({
  "title": "foxglove.SceneUpdate",
  "type": "object",
  "$defs": {
    "time": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
    "vector3": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}},
    "quaternion": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}},
    "pose": {"type": "object", "properties": {"position": {"$ref": "#/$defs/vector3"}, "orientation": {"$ref": "#/$defs/quaternion"}}},
    "color": {"type": "object", "properties": {"r": {"type": "number"}, "g": {"type": "number"}, "b": {"type": "number"}, "a": {"type": "number"}}},
    "sphere": {"type": "object", "properties": {"pose": {"$ref": "#/$defs/pose"}, "size": {"$ref": "#/$defs/vector3"}, "color": {"$ref": "#/$defs/color"}}},
    "line": {"type": "object", "properties": {"type": {"type": "integer"}, "pose": {"$ref": "#/$defs/pose"}, "thickness": {"type": "number"},
             "scale_invariant": {"type": "boolean"}, "points": {"type": "array", "items": {"$ref": "#/$defs/vector3"}},
             "color": {"$ref": "#/$defs/color"}, "colors": {"type": "array", "items": {"$ref": "#/$defs/color"}},
             "indices": {"type": "array", "items": {"type": "integer"}}}}
  },
  "properties": {
    "deletions": {"type": "array", "items": {"type": "object", "properties": {"timestamp": {"$ref": "#/$defs/time"}, "type": {"type": "integer"}, "id": {"type": "string"}}}},
    "entities": {"type": "array", "items": {"type": "object", "properties": {
      "timestamp": {"$ref": "#/$defs/time"}, "frame_id": {"type": "string"}, "id": {"type": "string"},
      "lifetime": {"$ref": "#/$defs/time"}, "frame_locked": {"type": "boolean"},
      "metadata": {"type": "array", "items": {"type": "object", "properties": {"key": {"type": "string"}, "value": {"type": "string"}}}},
      "arrows": {"type": "array"}, "cubes": {"type": "array"}, "spheres": {"type": "array", "items": {"$ref": "#/$defs/sphere"}},
      "cylinders": {"type": "array"}, "lines": {"type": "array", "items": {"$ref": "#/$defs/line"}},
      "triangles": {"type": "array"}, "texts": {"type": "array"}, "models": {"type": "array"}}}}
  }
})";

const char* kScalarSchema = R"({
  "title": "perimeter.Scalar",
  "description": "One value of a run's metrics (metrics.csv) at time t",
  "type": "object",
  "properties": {"t": {"type": "number", "description": "time [s]"}, "value": {"type": "number"}},
  "required": ["t", "value"]
})";

std::uint64_t to_ns(double t) { return static_cast<std::uint64_t>(std::llround(t * 1e9)); }

void num(std::string& b, double v) { format::append_shortest(b, v); }

void time_json(std::string& b, std::uint64_t ns) {
  b += "{\"sec\":";
  b += std::to_string(ns / 1000000000u);
  b += ",\"nsec\":";
  b += std::to_string(ns % 1000000000u);
  b += '}';
}

void vec(std::string& b, double x, double y, double z) {
  b += "{\"x\":";
  num(b, x);
  b += ",\"y\":";
  num(b, y);
  b += ",\"z\":";
  num(b, z);
  b += '}';
}

void colour(std::string& b, const double* c) {
  b += "{\"r\":";
  num(b, c[0]);
  b += ",\"g\":";
  num(b, c[1]);
  b += ",\"b\":";
  num(b, c[2]);
  b += ",\"a\":";
  num(b, c[3]);
  b += '}';
}

const char* kIdentity = "\"orientation\":{\"x\":0,\"y\":0,\"z\":0,\"w\":1}";

void sphere(std::string& b, const Vec3& q, double diameter, const double* c) {
  b += "{\"pose\":{\"position\":";
  vec(b, q.x(), q.y(), q.z());
  b += ',';
  b += kIdentity;
  b += "},\"size\":";
  vec(b, diameter, diameter, diameter);
  b += ",\"color\":";
  colour(b, c);
  b += '}';
}

// Opens a SceneEntity (everything up to its spheres' array contents).
void entity_begin(std::string& b, std::uint64_t ns, const char* id) {
  b += "{\"timestamp\":";
  time_json(b, ns);
  b += ",\"frame_id\":\"world\",\"id\":\"";
  b += id;
  b += "\",\"lifetime\":{\"sec\":0,\"nsec\":0},\"frame_locked\":false,\"metadata\":[],\"arrows\":[],\"cubes\":[],";
}
void entity_end_rest(std::string& b) { b += "\"triangles\":[],\"texts\":[],\"models\":[]}"; }

}  // namespace

McapExportInfo export_mcap(const std::filesystem::path& run_dir, const std::filesystem::path& file,
                           const McapExportOptions& o) {
  io::check_run_folder(run_dir);
  const io::Scenario sc = io::load_scenario_file((run_dir / io::run_folder::kScenarioYaml).string());
  const io::MetricsTable m = io::read_metrics_csv(run_dir / io::run_folder::kMetricsCsv);
  McapExportInfo info;
  info.robots = sc.robots.size();
  if (o.stride > 0) {
    info.stride = o.stride;
  } else {
    const double frames_allowed = std::max(1.0, static_cast<double>(o.max_spheres) / std::max(1.0, static_cast<double>(info.robots)));
    info.stride = std::max<std::size_t>(1, static_cast<std::size_t>(std::ceil(static_cast<double>(m.size()) / frames_allowed)));
  }

  McapWriter w(file);
  const auto scene = w.add_schema("foxglove.SceneUpdate", "jsonschema", kSceneUpdateSchema);
  const auto scalar = w.add_schema("perimeter.Scalar", "jsonschema", kScalarSchema);
  const auto ch_robots = w.add_channel(scene, "/robots", "json");
  const auto ch_curve = w.add_channel(scene, "/curve", "json");
  const auto ch_w = w.add_channel(scalar, "/metrics/W", "json", {{"unit", "1"}, {"equation", "W (6)"}});
  const auto ch_d = w.add_channel(scalar, "/metrics/min_distance", "json", {{"unit", "m"}});
  const auto ch_s = w.add_channel(scalar, "/metrics/sum_speed", "json", {{"unit", "m/s"}});

  auto scalar_msg = [&](std::uint16_t ch, double t, double v) {
    std::string b = "{\"t\":";
    num(b, t);
    b += ",\"value\":";
    num(b, v);
    b += '}';
    const auto ns = to_ns(t);
    w.write_message(ch, ns, ns, b);
  };
  for (std::size_t k = 0; k < m.size(); ++k) {
    scalar_msg(ch_w, m.t[k], m.W[k]);
    if (m.min_distance[k]) scalar_msg(ch_d, m.t[k], *m.min_distance[k]);
    scalar_msg(ch_s, m.t[k], m.sum_speed[k]);
  }

  std::unordered_map<int, std::size_t> index_of;
  for (std::size_t i = 0; i < sc.robots.size(); ++i) index_of[sc.robots[i].id] = i;
  std::vector<double> sensing(sc.robots.size());
  for (std::size_t i = 0; i < sc.robots.size(); ++i) sensing[i] = sc.robots[i].params.sensing_radius;
  const bool augmented = sc.robots.size() <= 200;
  const double aug_colour[4] = {0.6, 0.6, 0.9, 0.15};
  std::vector<double> rr;
  FrameStates states;
  std::string b;
  double first_t = 0.0;
  const std::filesystem::path traj_path = io::find_trajectory(run_dir);  // trajectory.bin or .csv
  const std::string traj = traj_path.string();
  io::FrameOptions fo;
  if (const auto sp = io::find_modulation_state(run_dir)) fo.states = *sp;
  auto write_frame = [&](double t, std::span<const io::TrajectoryRow> rows) {
    rr.resize(rows.size());
    std::vector<double> diameter(rows.size());
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const auto it = index_of.find(rows[k].id);
      if (it == index_of.end()) {
        throw InputError(traj + ": t = " + format::shortest(t) + ": robot id " + std::to_string(rows[k].id) +
                         " is not in scenario.yaml");
      }
      rr[k] = sensing[it->second];
      diameter[k] = 2.0 * sc.robots[it->second].params.radius;
    }
    frame_states(rows, rr, sc.team.augmented_radius, sc.team.epsilon, false, states);
    const std::uint64_t ns = to_ns(t);
    b.clear();
    b += "{\"deletions\":[],\"entities\":[";
    entity_begin(b, ns, "robots");
    b += "\"spheres\":[";
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const io::TrajectoryRow& r = rows[k];
      const double* c = states.emergency[k]   ? StateColours::emergency
                        : states.yielding[k] ? StateColours::yielding
                                             : StateColours::free;
      if (k) b += ',';
      sphere(b, r.q, diameter[k], c);
    }
    b += "],\"cylinders\":[],\"lines\":[],";
    entity_end_rest(b);
    if (augmented) {
      b += ',';
      entity_begin(b, ns, "augmented");
      b += "\"spheres\":[";
      for (std::size_t k = 0; k < rows.size(); ++k) {
        if (k) b += ',';
        sphere(b, rows[k].q, 2.0 * sc.team.augmented_radius, aug_colour);
      }
      b += "],\"cylinders\":[],\"lines\":[],";
      entity_end_rest(b);
    }
    b += "]}";
    w.write_message(ch_robots, ns, ns, b);
    ++info.frames_written;
  };
  bool first = true;
  const io::KeptFrames kept = io::for_each_kept_frame(traj_path, info.stride,
                                              [&](double t, std::span<const io::TrajectoryRow> rows) {
                                                if (first) first_t = t;
                                                first = false;
                                                write_frame(t, rows);
                                              }, fo);
  info.frames = kept.frames;
  const Vec3 lo = kept.lo, hi = kept.hi;
  if (info.frames == 0) throw InputError(traj + ": no rows");

  // Gamma, once, at the first time (written last: its extent is the robots').
  const std::vector<CurvePolyline> pieces = trace_curve(sc.curve, trace_box_for(lo, hi));
  const std::uint64_t ns0 = to_ns(first_t);
  const double curve_colour[4] = {1.0, 0.85, 0.1, 1.0};  // visible on dark and light backgrounds
  b.clear();
  b += "{\"deletions\":[],\"entities\":[";
  entity_begin(b, ns0, "curve");
  b += "\"spheres\":[],\"cylinders\":[],\"lines\":[";
  for (std::size_t c = 0; c < pieces.size(); ++c) {
    if (c) b += ',';
    b += "{\"type\":0,\"pose\":{\"position\":{\"x\":0,\"y\":0,\"z\":0},";
    b += kIdentity;
    b += "},\"thickness\":0.03,\"scale_invariant\":false,\"points\":[";
    const auto& pts = pieces[c].points;
    const std::size_t n = pts.size() + (pieces[c].closed ? 1 : 0);
    for (std::size_t k = 0; k < n; ++k) {
      if (k) b += ',';
      const Vec3& p = pts[k % pts.size()];
      vec(b, p.x(), p.y(), p.z());
    }
    b += "],\"color\":";
    colour(b, curve_colour);
    b += ",\"colors\":[],\"indices\":[]}";
  }
  b += "],";
  entity_end_rest(b);
  b += "]}";
  w.write_message(ch_curve, ns0, ns0, b);
  w.close();
  info.messages = w.message_count();
  return info;
}

}  // namespace perimeter::report
