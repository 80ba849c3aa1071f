// SPDX-License-Identifier: MIT
#include "perimeter/report/mcap_export.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <unordered_map>

#include "perimeter/core/format.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/io/run_folder.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/metrics/team_metrics.hpp"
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

// foxglove.PoseInFrame and foxglove.PosesInFrame, as Foxglove defines them
// (@foxglove/schemas; the MCAP test checks these against Foxglove's own).
#define PERIMETER_POSE_DEFS \
  "\"$defs\": {" \
  "\"time\": {\"type\": \"object\", \"properties\": {\"sec\": {\"type\": \"integer\", \"minimum\": 0}, \"nsec\": {\"type\": \"integer\", \"minimum\": 0, \"maximum\": 999999999}}}," \
  "\"vector3\": {\"type\": \"object\", \"properties\": {\"x\": {\"type\": \"number\"}, \"y\": {\"type\": \"number\"}, \"z\": {\"type\": \"number\"}}, \"required\": [\"x\", \"y\", \"z\"]}," \
  "\"quaternion\": {\"type\": \"object\", \"properties\": {\"x\": {\"type\": \"number\"}, \"y\": {\"type\": \"number\"}, \"z\": {\"type\": \"number\"}, \"w\": {\"type\": \"number\"}}, \"required\": [\"x\", \"y\", \"z\", \"w\"]}," \
  "\"pose\": {\"type\": \"object\", \"properties\": {\"position\": {\"$ref\": \"#/$defs/vector3\"}, \"orientation\": {\"$ref\": \"#/$defs/quaternion\"}}, \"required\": [\"position\", \"orientation\"]}}"

const char* kPoseInFrameSchema =
    "{\"title\": \"foxglove.PoseInFrame\", \"type\": \"object\", " PERIMETER_POSE_DEFS
    ", \"properties\": {\"timestamp\": {\"$ref\": \"#/$defs/time\"}, \"frame_id\": {\"type\": \"string\"}, "
    "\"pose\": {\"$ref\": \"#/$defs/pose\"}}, \"required\": [\"timestamp\", \"frame_id\", \"pose\"]}";

const char* kPosesInFrameSchema =
    "{\"title\": \"foxglove.PosesInFrame\", \"type\": \"object\", " PERIMETER_POSE_DEFS
    ", \"properties\": {\"timestamp\": {\"$ref\": \"#/$defs/time\"}, \"frame_id\": {\"type\": \"string\"}, "
    "\"poses\": {\"type\": \"array\", \"items\": {\"$ref\": \"#/$defs/pose\"}}}, \"required\": [\"timestamp\", "
    "\"frame_id\", \"poses\"]}";
const char* kFrameTransformsSchema =
    "{\"title\": \"foxglove.FrameTransforms\", \"type\": \"object\", " PERIMETER_POSE_DEFS
    ", \"properties\": {\"transforms\": {\"type\": \"array\", \"items\": {\"type\": \"object\", \"properties\": {"
    "\"timestamp\": {\"$ref\": \"#/$defs/time\"}, \"parent_frame_id\": {\"type\": \"string\"}, "
    "\"child_frame_id\": {\"type\": \"string\"}, \"translation\": {\"$ref\": \"#/$defs/vector3\"}, "
    "\"rotation\": {\"$ref\": \"#/$defs/quaternion\"}}, \"required\": [\"timestamp\", \"parent_frame_id\", "
    "\"child_frame_id\", \"translation\", \"rotation\"]}}}, \"required\": [\"transforms\"]}";
#undef PERIMETER_POSE_DEFS

// One robot's state at one logged step (the trajectory's row, its recorded
// or re-derived modulation state, and a quadrotor's vehicle_state.csv row).
const char* kRobotStateSchema = R"json({
  "title": "perimeter.RobotState",
  "description": "One robot at one logged step of a perimeter run (docs/run_folder.md)",
  "type": "object",
  "$defs": {
    "vector3": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}}},
    "quaternion": {"type": "object", "properties": {"x": {"type": "number"}, "y": {"type": "number"}, "z": {"type": "number"}, "w": {"type": "number"}}}
  },
  "properties": {
    "timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
    "t": {"type": "number", "description": "time [s]"},
    "id": {"type": "integer"},
    "position": {"$ref": "#/$defs/vector3", "description": "q [m] (quadrotors: true)"},
    "velocity": {"$ref": "#/$defs/vector3", "description": "kinematic: the command v; quadrotors: true qdot [m/s]"},
    "alpha1": {"type": "number"}, "alpha2": {"type": "number"},
    "V": {"type": "number", "description": "alpha1^2 + alpha2^2 (eq. 6's term)"},
    "phi": {"type": "number", "description": "eq. (5)"}, "lambda": {"type": "number", "description": "eq. (5)"},
    "rho": {"type": "number", "description": "eq. (5)"},
    "state": {"type": "string", "enum": ["free", "yielding", "emergency"]},
    "state_code": {"type": "integer", "description": "0 free, 1 yielding, 2 emergency stop"},
    "state_source": {"type": "string", "enum": ["recorded", "re-derived"]},
    "attitude": {"$ref": "#/$defs/quaternion", "description": "quadrotors: body to world"},
    "omega": {"$ref": "#/$defs/vector3", "description": "quadrotors: body rates [rad/s]"},
    "thrust": {"type": "number", "description": "quadrotors: collective thrust [N]"},
    "rotor_thrusts": {"type": "array", "items": {"type": "number"}, "description": "quadrotors: f1..f4 [N]"},
    "v_cmd": {"$ref": "#/$defs/vector3", "description": "quadrotors: velocity command [m/s]"},
    "velocity_error": {"type": "number", "description": "quadrotors: |v_cmd - qdot| [m/s]"},
    "position_error": {"type": "number", "description": "quadrotors: |q_d - q| [m]"},
    "tilt_deg": {"type": "number", "description": "quadrotors: angle of b3 from e3 [deg]"}
  },
  "required": ["timestamp", "t", "id", "position", "velocity", "phi", "lambda", "rho", "state"]
})json";

// Every robot's modulation at one logged step, for any team size (the
// per-robot /robot_<id>/state topics stop at McapExportOptions::per_robot_topics):
// arrays in the frame's row order, ids[k] the robot of entry k (a Plot
// panel's message path: /robots/state.phi[k]).
const char* kRobotStatesSchema = R"json({
  "title": "perimeter.RobotStates",
  "description": "Every robot at one logged step of a perimeter run (docs/run_folder.md); entry k of each array is robot ids[k]",
  "type": "object",
  "properties": {
    "timestamp": {"type": "object", "properties": {"sec": {"type": "integer"}, "nsec": {"type": "integer"}}},
    "t": {"type": "number", "description": "time [s]"},
    "ids": {"type": "array", "items": {"type": "integer"}},
    "phi": {"type": "array", "items": {"type": "number"}, "description": "eq. (5)"},
    "lambda": {"type": "array", "items": {"type": "number"}, "description": "eq. (5)"},
    "rho": {"type": "array", "items": {"type": "number"}, "description": "eq. (5)"},
    "V": {"type": "array", "items": {"type": "number"}, "description": "alpha1^2 + alpha2^2 (eq. 6's term)"},
    "state_code": {"type": "array", "items": {"type": "integer"}, "description": "0 free, 1 yielding, 2 emergency stop"},
    "state_source": {"type": "string", "enum": ["recorded", "re-derived"]}
  },
  "required": ["timestamp", "t", "ids", "phi", "lambda", "rho", "V", "state_code", "state_source"]
})json";

// 0 free, 1 yielding, 2 emergency stop (RobotState's and RobotStates' state_code).
int state_code(const FrameStates& s, std::size_t k) { return s.emergency[k] ? 2 : s.yielding[k] ? 1 : 0; }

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

constexpr double kThrustColour[4] = {0.30, 0.55, 1.00, 0.9};
constexpr double kArmColour[4] = {0.15, 0.15, 0.15, 1.0};

const char* kIdentity = "\"orientation\":{\"x\":0,\"y\":0,\"z\":0,\"w\":1}";

// A unit quaternion x, y, z, w (Eigen's storage order).
using Quat = Eigen::Quaterniond;

// {"x":..,"y":..,"z":..,"w":..} (foxglove.Quaternion).
void quaternion(std::string& b, const Quat& q) {
  b += "{\"x\":";
  num(b, q.x());
  b += ",\"y\":";
  num(b, q.y());
  b += ",\"z\":";
  num(b, q.z());
  b += ",\"w\":";
  num(b, q.w());
  b += '}';
}

void orientation(std::string& b, const Quat& q) {
  b += "\"orientation\":";
  quaternion(b, q);
}

void pose(std::string& b, const Vec3& p, const Quat& q) {
  b += "{\"position\":";
  vec(b, p.x(), p.y(), p.z());
  b += ',';
  orientation(b, q);
  b += '}';
}

// A row's attitude: the vehicle's (vehicle_state.csv); a kinematic robot
// (a point: eq. (1) has no attitude) is drawn level, turned about z to its
// heading, the direction of its horizontal velocity. `yaw` is the robot's
// last heading [rad], kept while it moves slower than 1e-6 m/s in x, y (so
// a robot that stops keeps facing where it went; 0, along +x, until it
// first moves).
Quat attitude_of(const io::TrajectoryRow& r, double& yaw) {
  if (r.vehicle) {
    const auto& v = *r.vehicle;
    return Quat(v[3], v[0], v[1], v[2]);  // Eigen's constructor takes w first
  }
  if (std::hypot(r.v.x(), r.v.y()) > 1e-6) yaw = std::atan2(r.v.y(), r.v.x());
  return Quat(std::cos(0.5 * yaw), 0.0, 0.0, std::sin(0.5 * yaw));
}

void sphere(std::string& b, const Vec3& q, double diameter, const double* c, const Quat& att = Quat::Identity()) {
  b += "{\"pose\":";
  pose(b, q, att);
  b += ",\"size\":";
  vec(b, diameter, diameter, diameter);
  b += ",\"color\":";
  colour(b, c);
  b += '}';
}

// Opens a SceneEntity (everything up to its spheres' array contents).
// With `empty_arrows_cubes` false the caller writes "arrows" and "cubes" itself.
void entity_begin(std::string& b, std::uint64_t ns, const char* id, bool empty_arrows_cubes = true) {
  b += "{\"timestamp\":";
  time_json(b, ns);
  b += ",\"frame_id\":\"world\",\"id\":\"";
  b += id;
  b += "\",\"lifetime\":{\"sec\":0,\"nsec\":0},\"frame_locked\":false,\"metadata\":[],";
  if (empty_arrows_cubes) b += "\"arrows\":[],\"cubes\":[],";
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
  const auto poses_schema = w.add_schema("foxglove.PosesInFrame", "jsonschema", kPosesInFrameSchema);
  const auto ch_poses = w.add_channel(poses_schema, "/robots/poses", "json");
  // Every robot's modulation in one message per frame, for any team size.
  const auto states_schema = w.add_schema("perimeter.RobotStates", "jsonschema", kRobotStatesSchema);
  const auto ch_states = w.add_channel(states_schema, "/robots/state", "json");
  // One pose and one state topic per robot, for teams small enough to list them.
  const bool per_robot = sc.robots.size() <= o.per_robot_topics;
  std::vector<std::uint16_t> ch_pose_of, ch_state_of;
  std::uint16_t ch_tf = 0;
  if (per_robot) {
    const auto tf_schema = w.add_schema("foxglove.FrameTransforms", "jsonschema", kFrameTransformsSchema);
    ch_tf = w.add_channel(tf_schema, "/tf", "json");
    const auto pose_schema = w.add_schema("foxglove.PoseInFrame", "jsonschema", kPoseInFrameSchema);
    const auto state_schema = w.add_schema("perimeter.RobotState", "jsonschema", kRobotStateSchema);
    for (const auto& r : sc.robots) {
      const std::string base = "/robot_" + std::to_string(r.id);
      ch_pose_of.push_back(w.add_channel(pose_schema, base + "/pose", "json"));
      ch_state_of.push_back(w.add_channel(state_schema, base + "/state", "json"));
    }
  }
  const bool quadrotor = sc.model == config::Model::quadrotor;
  const double arm = sc.vehicle.params.d;
  const double weight = sc.vehicle.params.mass * sc.vehicle.params.g;
  // Rotor arms: along b1 and b2 (plus layout), turned by 45 degrees about b3 (x layout).
  const Quat arms_turn = sc.vehicle.params.layout == dynamics::RotorLayout::x
                             ? Quat(Eigen::AngleAxisd(-std::numbers::pi / 4, Vec3::UnitZ()))
                             : Quat::Identity();
  // An arrow's identity pose points along +x: turned by -90 degrees about y it points along b3.
  const Quat arrow_up(Eigen::AngleAxisd(-std::numbers::pi / 2, Vec3::UnitY()));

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
  if (const auto vp = io::find_vehicle_state(run_dir)) fo.vehicles = *vp;
  std::vector<std::size_t> robot_index;
  std::vector<double> heading(sc.robots.size(), 0.0);  // kinematic robots' last heading (attitude_of)
  std::vector<Quat> att;                                // this frame's attitudes, row by row
  auto write_frame = [&](double t, std::span<const io::TrajectoryRow> rows) {
    rr.resize(rows.size());
    robot_index.resize(rows.size());
    att.resize(rows.size());
    std::vector<double> diameter(rows.size());
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const auto it = index_of.find(rows[k].id);
      if (it == index_of.end()) {
        throw InputError(traj + ": t = " + format::shortest(t) + ": robot id " + std::to_string(rows[k].id) +
                         " is not in scenario.yaml");
      }
      rr[k] = sensing[it->second];
      robot_index[k] = it->second;
      diameter[k] = 2.0 * sc.robots[it->second].params.radius;
      att[k] = attitude_of(rows[k], heading[it->second]);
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
      sphere(b, r.q, diameter[k], c, att[k]);
    }
    b += "],\"cylinders\":[],\"lines\":[],";
    entity_end_rest(b);
    if (quadrotor && !fo.vehicles.empty()) {
      // Each vehicle as its attitude shows it: two crossed rotor arms (cubes
      // of 2 d x 0.04 x 0.02 m) and an arrow along b3 of 0.3 m per m g of thrust.
      b += ',';
      entity_begin(b, ns, "bodies", false);
      b += "\"arrows\":[";
      for (std::size_t k = 0; k < rows.size(); ++k) {
        const io::TrajectoryRow& r = rows[k];
        const Quat& a = att[k];
        const double f = r.vehicle ? (*r.vehicle)[7] : weight;
        if (k) b += ',';
        b += "{\"pose\":";
        pose(b, r.q, a * arrow_up);
        b += ",\"shaft_length\":";
        num(b, 0.3 * f / weight);
        b += ",\"shaft_diameter\":0.02,\"head_length\":0.06,\"head_diameter\":0.05,\"color\":";
        colour(b, kThrustColour);
        b += '}';
      }
      b += "],\"cubes\":[";
      for (std::size_t k = 0; k < rows.size(); ++k) {
        const io::TrajectoryRow& r = rows[k];
        const Quat arms = att[k] * arms_turn;
        for (int a = 0; a < 2; ++a) {
          if (k || a) b += ',';
          b += "{\"pose\":";
          pose(b, r.q, arms);
          b += ",\"size\":";
          if (a == 0) vec(b, 2.0 * arm, 0.04, 0.02);
          else vec(b, 0.04, 2.0 * arm, 0.02);
          b += ",\"color\":";
          colour(b, kArmColour);
          b += '}';
        }
      }
      b += "],\"spheres\":[],\"cylinders\":[],\"lines\":[],";
      entity_end_rest(b);
    }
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

    // foxglove.PosesInFrame: every robot's pose (quadrotors: attitude; kinematic: level, heading).
    b.clear();
    b += "{\"timestamp\":";
    time_json(b, ns);
    b += ",\"frame_id\":\"world\",\"poses\":[";
    for (std::size_t k = 0; k < rows.size(); ++k) {
      if (k) b += ',';
      pose(b, rows[k].q, att[k]);
    }
    b += "]}";
    w.write_message(ch_poses, ns, ns, b);
    // perimeter.RobotStates: every robot's phi, lambda, rho, V and state.
    b.clear();
    b += "{\"timestamp\":";
    time_json(b, ns);
    b += ",\"t\":";
    num(b, t);
    auto array = [&](const char* key, auto&& value_of) {
      b += ",\"";
      b += key;
      b += "\":[";
      for (std::size_t k = 0; k < rows.size(); ++k) {
        if (k) b += ',';
        value_of(k);
      }
      b += ']';
    };
    array("ids", [&](std::size_t k) { b += std::to_string(rows[k].id); });
    array("phi", [&](std::size_t k) { num(b, rows[k].phi); });
    array("lambda", [&](std::size_t k) { num(b, rows[k].lambda); });
    array("rho", [&](std::size_t k) { num(b, rows[k].rho); });
    array("V", [&](std::size_t k) { num(b, metrics::lyapunov_V(rows[k].alpha1, rows[k].alpha2)); });
    array("state_code", [&](std::size_t k) { b += static_cast<char>('0' + state_code(states, k)); });
    b += ",\"state_source\":\"";
    b += states.recorded ? "recorded" : "re-derived";
    b += "\"}";
    w.write_message(ch_states, ns, ns, b);
    if (!per_robot) return;
    // foxglove.FrameTransforms: frame robot_<id> at the robot, turned by its attitude (world -> robot_<id>).
    b.clear();
    b += "{\"transforms\":[";
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const io::TrajectoryRow& r = rows[k];
      const Quat& q = att[k];
      if (k) b += ',';
      b += "{\"timestamp\":";
      time_json(b, ns);
      b += ",\"parent_frame_id\":\"world\",\"child_frame_id\":\"robot_" + std::to_string(r.id) + "\",\"translation\":";
      vec(b, r.q.x(), r.q.y(), r.q.z());
      b += ",\"rotation\":";
      quaternion(b, q);
      b += '}';
    }
    b += "]}";
    w.write_message(ch_tf, ns, ns, b);
    for (std::size_t k = 0; k < rows.size(); ++k) {
      const io::TrajectoryRow& r = rows[k];
      const std::size_t i = robot_index[k];
      b.clear();
      b += "{\"timestamp\":";
      time_json(b, ns);
      b += ",\"frame_id\":\"world\",\"pose\":";
      pose(b, r.q, att[k]);
      b += '}';
      w.write_message(ch_pose_of[i], ns, ns, b);
      const int code = state_code(states, k);
      static const char* const kNames[3] = {"free", "yielding", "emergency"};
      b.clear();
      b += "{\"timestamp\":";
      time_json(b, ns);
      b += ",\"t\":";
      num(b, t);
      b += ",\"id\":" + std::to_string(r.id) + ",\"position\":";
      vec(b, r.q.x(), r.q.y(), r.q.z());
      b += ",\"velocity\":";
      vec(b, r.v.x(), r.v.y(), r.v.z());
      b += ",\"alpha1\":";
      num(b, r.alpha1);
      b += ",\"alpha2\":";
      num(b, r.alpha2);
      b += ",\"V\":";
      num(b, metrics::lyapunov_V(r.alpha1, r.alpha2));
      b += ",\"phi\":";
      num(b, r.phi);
      b += ",\"lambda\":";
      num(b, r.lambda);
      b += ",\"rho\":";
      num(b, r.rho);
      b += ",\"state\":\"";
      b += kNames[code];
      b += "\",\"state_code\":" + std::to_string(code) + ",\"state_source\":\"";
      b += states.recorded ? "recorded" : "re-derived";
      b += '"';
      if (r.vehicle) {
        const auto& v = *r.vehicle;
        b += ",\"attitude\":{\"x\":";
        num(b, v[0]);
        b += ",\"y\":";
        num(b, v[1]);
        b += ",\"z\":";
        num(b, v[2]);
        b += ",\"w\":";
        num(b, v[3]);
        b += "},\"omega\":";
        vec(b, v[4], v[5], v[6]);
        b += ",\"thrust\":";
        num(b, v[7]);
        b += ",\"rotor_thrusts\":[";
        for (int j = 0; j < 4; ++j) {
          if (j) b += ',';
          num(b, v[8 + static_cast<std::size_t>(j)]);
        }
        b += "],\"v_cmd\":";
        vec(b, v[12], v[13], v[14]);
        b += ",\"velocity_error\":";
        num(b, v[15]);
        b += ",\"position_error\":";
        num(b, v[16]);
        b += ",\"tilt_deg\":";
        num(b, v[17]);
      }
      b += '}';
      w.write_message(ch_state_of[i], ns, ns, b);
    }
  };
  bool first = true;
  const io::KeptFrames kept = io::for_each_kept_frame(traj_path, info.stride,
                                              [&](double t, std::span<const io::TrajectoryRow> rows) {
                                                if (first) first_t = t;
                                                first = false;
                                                write_frame(t, rows);
                                              }, fo);
  info.frames = kept.frames;
  info.per_robot = per_robot;
  info.attitude = !fo.vehicles.empty();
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
