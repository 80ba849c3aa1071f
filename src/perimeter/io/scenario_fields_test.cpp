// SPDX-License-Identifier: MIT
// The one field list (issue 15, item 5): every field it names is read under
// that name, refused with that name, written by every style, and every
// style reads back to the same scenario.
#include "perimeter/io/scenario_fields.hpp"

#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <set>
#include <string>

#include "perimeter/core/error.hpp"

namespace perimeter::io {
namespace {

namespace fields = scenario_fields;

// Every section present, every optional field set, every value off its
// default: a quadrotor team with sensing, spacing, surveillance and flight.
const char* kKitchenSink = R"(name: sink
curve: {preset: paper, a: 0.31}
team:
  augmented_radius: 0.55
  epsilon: 0.12
  defaults: {radius: 0.25, sensing_radius: 1.5}
  robots:
    - {id: 0, position: [1.3184, 0.4078, 1.0]}
    - {id: 1, position: [0.306, 1.3456, 1.0], radius: 0.2}
    - {id: 2, position: [-1.1, 0.8, 1.0]}
control: {v_max: 0.25, saturation: scaled, priority_tolerance: 0.01}
simulation: {model: quadrotor, dt: 0.01, duration: 3, seed: 7, convergence_tolerance: 0.001}
vehicle: {preset: crazyflie, mass: 0.04, arm: 0.05, yaw_coefficient: 0.006, tau_m: 0.01, f_max: 0.2, drag: 0.01,
          layout: x, k_q: 0.2, k_v: 0.1, k_R: 0.01, k_Omega: 0.001}
pipeline: {physics_rate: 500, mocap_rate: 100, mocap_noise: 0.002, mocap_latency: 0.004, control_rate: 100,
           radio_rate: 100, radio_latency: 0.002, radio_loss: 0.01, seed: 3, acceleration_limit: none,
           velocity_filter: 0.03}
sensing: {model: gaussian, noise: 0.01, dropout: 0.05, delay: 0.02, rate: 25, seed: 4}
spacing: {enabled: true, nominal_speed: 0.15, gain: 0.6, min_speed: 0.05, max_speed: 0.24, ring_timeout: 0.9,
          compensation: 0.1, box: [-4, 4, -4, 4]}
surveillance: {bins: 50, watch_distance: 0.7, from: 1}
flight:
  ground: 0.01
  takeoff_height: 0.9
  takeoff_speed: 0.4
  land_speed: 0.25
  goto_speed: 0.45
  arrive_tolerance: 0.04
  clearance: 0.12
  goto: sequential
  geofence: {box: {min: [-5, -5, -0.5], max: [5, 5, 3]}, margin: 0.25, lookahead: 0.4}
  failsafe: {pose_timeout: 0.3, neighbour_timeout: 0.9, operator_timeout: 0.5, hover_time: 1.5, stop_hover_time: 0.8,
             future_stamp: 0.2, stale_stamp: 0.6}
)";

// The node of a dotted section ("flight.failsafe") in a parsed scenario.
YAML::Node at(YAML::Node root, std::string_view section) {
  YAML::Node n = root;
  std::size_t from = 0;
  while (true) {
    const std::size_t dot = section.find('.', from);
    n.reset(n[std::string(section.substr(from, dot - from))]);  // rebind (operator= would assign into root)
    if (dot == std::string_view::npos) return n;
    from = dot + 1;
  }
}

TEST(ScenarioFields, EveryStyleReadsBackToTheSameScenario) {
  const Scenario sc = parse_scenario(kKitchenSink, "sink.yaml");
  const std::string full = to_yaml(sc);
  EXPECT_EQ(to_yaml(parse_scenario(full, "full.yaml")), full);
  EXPECT_EQ(to_yaml(parse_scenario(to_yaml(sc, WriteStyle::minimal), "minimal.yaml")), full);
  EXPECT_EQ(to_yaml(parse_scenario(to_json(sc), "json.yaml")), full);  // JSON is YAML
  // The built-in default, and minimal style leaving its defaults out.
  const Scenario d = parse_scenario(default_scenario_yaml(), "<default>");
  const std::string minimal = to_yaml(d, WriteStyle::minimal);
  EXPECT_EQ(to_yaml(parse_scenario(minimal, "m.yaml")), to_yaml(d));
  EXPECT_EQ(minimal.find("priority_tolerance"), std::string::npos) << minimal;  // 0: the reader's default
  EXPECT_NE(minimal.find("  v_max: 0.2\n"), std::string::npos) << minimal;        // shown, shortest form
}

TEST(ScenarioFields, EveryFieldIsWrittenUnderItsNameAndHoldsTheValueRead) {
  const Scenario sc = parse_scenario(kKitchenSink, "sink.yaml");
  const YAML::Node given = YAML::Load(kKitchenSink);
  const std::pair<std::string, bool> forms[] = {{to_yaml(sc), false}, {to_json(sc), false}, {to_yaml(sc, WriteStyle::minimal), true}};
  for (const auto& [text, minimal] : forms) {
    const YAML::Node written = YAML::Load(text);
    for (const fields::Section& s : fields::sections()) {
      for (const fields::Field& f : s.fields) {
        const std::string name = std::string(s.name) + "." + std::string(f.key);
        const YAML::Node w = at(written, s.name)[std::string(f.key)];
        const YAML::Node g = at(given, s.name)[std::string(f.key)];
        ASSERT_TRUE(g) << name << " is not in the test's scenario";
        // Every value above is off its default but the words sensing.model
        // (gaussian) and flight.goto (sequential), the only ones there are.
        if (minimal && f.kind == fields::Kind::choice && !w) continue;
        ASSERT_TRUE(w) << name << " not written:\n" << text;
        if (f.kind == fields::Kind::choice || g.Scalar() == "none" || f.kind == fields::Kind::flag) {
          EXPECT_EQ(w.Scalar(), g.Scalar()) << name;
        } else {
          EXPECT_EQ(w.as<double>(), g.as<double>()) << name;  // every value of the file is exact in binary64 text
        }
      }
    }
  }
}

TEST(ScenarioFields, EveryFieldIsRefusedUnderItsNameOnItsLine) {
  for (const fields::Section& s : fields::sections()) {
    for (const fields::Field& f : s.fields) {
      YAML::Node root = YAML::Load(kKitchenSink);
      at(root, s.name)[std::string(f.key)] = YAML::Load("[1, 2]");  // a list: no field takes one
      YAML::Emitter e;
      e << root;
      const std::string name = std::string(s.name) + "." + std::string(f.key);
      // Where the list is in the text written (yaml-cpp's own mark of it).
      const int line = at(YAML::Load(e.c_str()), s.name)[std::string(f.key)].Mark().line + 1;
      try {
        (void)parse_scenario(e.c_str(), "bad.yaml");
        ADD_FAILURE() << name << ": a list was accepted";
      } catch (const InputError& err) {
        const std::string what = err.what();
        EXPECT_NE(what.find(": " + name + ": "), std::string::npos) << what;
        EXPECT_EQ(what.rfind("bad.yaml:" + std::to_string(line) + ":", 0), 0u) << what << " (the list is on line " << line << ")";
      }
    }
  }
}

TEST(ScenarioFields, AnUnknownKeyNamesTheKeysOfTheList) {
  for (const char* section : {"control", "simulation", "sensing", "surveillance"}) {
    YAML::Node root = YAML::Load(kKitchenSink);
    at(root, section)["bogus"] = 1;
    YAML::Emitter e;
    e << root;
    try {
      (void)parse_scenario(e.c_str(), "bad.yaml");
      ADD_FAILURE() << section << ".bogus accepted";
    } catch (const InputError& err) {
      std::string keys;
      for (const std::string& k : fields::keys(fields::section(section))) keys += (keys.empty() ? "" : ", ") + k;
      EXPECT_NE(std::string(err.what()).find("(expected one of: " + keys + ")"), std::string::npos) << err.what();
    }
  }
}

TEST(ScenarioFields, TheReferenceListsEveryFieldOnce) {
  const std::string md = fields::markdown();
  std::set<std::string> seen;
  for (const fields::Section& s : fields::sections()) {
    EXPECT_NE(md.find("## `" + std::string(s.name) + "`"), std::string::npos) << s.name;
    for (const fields::Field& f : s.fields) {
      EXPECT_TRUE(seen.insert(std::string(s.name) + "." + std::string(f.key)).second) << s.name << "." << f.key;
      EXPECT_FALSE(f.doc.empty()) << f.key;
      EXPECT_EQ(f.kind == fields::Kind::choice, f.choice != nullptr) << f.key;
      EXPECT_EQ(f.kind != fields::Kind::choice, f.ref != nullptr) << f.key;
      if (f.resolved) {  // written as a number (ScenarioSink::real) in full style: it must hold one
        Scenario probe;
        probe.flight.geofence = config::Geofence{};
        const fields::Ref r = f.ref(probe);
        EXPECT_TRUE(r.real || r.maybe) << f.key;
      }
    }
  }
  EXPECT_EQ(seen.size(), 68u);  // a field added to the list is counted here on purpose
}

}  // namespace
}  // namespace perimeter::io
