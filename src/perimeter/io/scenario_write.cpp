// SPDX-License-Identifier: MIT
// The built-in default scenario and scenario.yaml: the resolved scenario
// written so that parse_scenario() reads back the same scenario.
#include <yaml-cpp/yaml.h>

#include <charconv>
#include <ostream>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

#include "perimeter/core/error.hpp"
#include "perimeter/core/format.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/io/scenario_internal.hpp"

namespace perimeter::io {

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
    if (v.params.layout == dynamics::RotorLayout::custom) {
      // YAML's vehicle.layout is plus or x: never write another geometry as one of them.
      throw InputError(sc.source + ": vehicle.layout: a custom rotor geometry (RotorLayout::custom, set from C++ or "
                       "Python) has no scenario form (expected plus or x)");
    }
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
  if (!sc.sensing.is_default()) {  // only then: default run folders keep their bytes
    const auto& s = sc.sensing;
    out << YAML::Key << "sensing" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "model" << YAML::Value << s.model;
    out << YAML::Key << "noise" << YAML::Value << s.noise;
    out << YAML::Key << "dropout" << YAML::Value << s.dropout;
    out << YAML::Key << "delay" << YAML::Value << s.delay;
    if (s.rate) out << YAML::Key << "rate" << YAML::Value << *s.rate;
    out << YAML::Key << "seed" << YAML::Value << s.seed;
    out << YAML::EndMap;
  }
  if (!sc.spacing.is_default()) {  // only then (docs/spacing.md): run folders without it keep their bytes
    const auto& s = sc.spacing;
    const control::SpacingParams p = s.resolve(sc.team.v_max);  // every value used, resolved
    out << YAML::Key << "spacing" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "enabled" << YAML::Value << (s.enabled ? "true" : "false");
    out << YAML::Key << "nominal_speed" << YAML::Value << p.nominal_speed;
    out << YAML::Key << "gain" << YAML::Value << p.gain;
    out << YAML::Key << "min_speed" << YAML::Value << p.min_speed;
    out << YAML::Key << "max_speed" << YAML::Value << p.max_speed;
    out << YAML::Key << "ring_timeout" << YAML::Value << p.ring_timeout;
    out << YAML::Key << "compensation" << YAML::Value << p.compensation;
    if (s.box) {
      out << YAML::Key << "box" << YAML::Value << YAML::Flow << YAML::BeginSeq << s.box->x_min << s.box->x_max
          << s.box->y_min << s.box->y_max << YAML::EndSeq;
    }
    out << YAML::EndMap;
  }
  if (!sc.failures.empty()) {
    out << YAML::Key << "failures" << YAML::Value << YAML::BeginSeq;
    for (const config::RobotFailure& f : sc.failures) {
      out << YAML::Flow << YAML::BeginMap << YAML::Key << "id" << YAML::Value << f.id << YAML::Key << "at"
          << YAML::Value << f.at << YAML::Key << "mode" << YAML::Value << config::to_string(f.mode) << YAML::EndMap;
    }
    out << YAML::EndSeq;
  }
  scenario_detail::write_flight(out, sc);
  if (!sc.surveillance.is_default()) {  // only then: default run folders keep their bytes
    const auto& s = sc.surveillance;
    out << YAML::Key << "surveillance" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "bins" << YAML::Value << s.bins;
    if (s.watch_distance) out << YAML::Key << "watch_distance" << YAML::Value << *s.watch_distance;
    if (s.from) out << YAML::Key << "from" << YAML::Value << *s.from;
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
  auto put = [&](double v) { format::append_general(list, v, 17); };  // as yaml-cpp's emitter with SetDoublePrecision(17): %.17g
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
