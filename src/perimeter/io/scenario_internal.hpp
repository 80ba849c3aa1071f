// SPDX-License-Identifier: MIT
// Shared by the scenario reader's files (scenario.cpp: the sections;
// scenario_team.cpp: the team and its layouts; scenario_validate.cpp: the
// checks on the resolved scenario; scenario_write.cpp: scenario.yaml).
// Not installed as an interface: internal to io/.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <sstream>
#include <string>

#include "perimeter/core/format.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/io/yaml_reader.hpp"

namespace perimeter::io {
class ScenarioSink;
}

namespace perimeter::io::scenario_detail {

// Resource limits (docs/limits.md), all checked before anything is
// allocated or run.
constexpr std::size_t kMaxSteps = 100'000'000;
constexpr std::size_t kMaxRobots = 10'000'000;
constexpr double kMaxPhysicsTicks = 1e10;     // quadrotor: duration * physics_rate
constexpr double kMinSigma = 1e-6, kMaxSigma = 1e6;  // |curve.sigma|
constexpr double kMinScale = 1e-6, kMaxScale = 1e6;  // curve.scale
constexpr std::size_t kMaxNameLength = 200;   // scenario name (a folder name under runs/)

// Numbers in messages: 12 significant digits, so that 0.3 + 0.35 reads 0.65.
inline std::string num(double v) { return format::general(v, 12); }  // core/format.hpp


/// `team:` (robots listed and generated; ids, lines). Uses sc.seed, sc.team
/// and sc.curve, so it runs after the curve, control and simulation.
void read_team(const YamlReader& rd, const YAML::Node& node, Scenario& sc);

/// Checks that void no guarantee are errors; those that void the paper's
/// guarantees are warnings (sc.warnings; the run still happens).
void validate(Scenario& sc);

/// `flight:` (scenario_flight.cpp, docs/flying.md): read_flight after the
/// simulation section, validate_flight once the team is resolved (the
/// flight plan needs the robots), write_flight into scenario.yaml (only
/// when the section was given).
void read_flight(const YamlReader& rd, const YAML::Node& node, Scenario& sc);
void validate_flight(const YamlReader& rd, const YAML::Node& node, Scenario& sc);
void write_flight(ScenarioSink& out, const Scenario& sc, WriteStyle style, const Scenario& defaults);

}  // namespace perimeter::io::scenario_detail
