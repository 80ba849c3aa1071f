// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

#include "perimeter/config/flight_config.hpp"
#include "perimeter/config/model.hpp"
#include "perimeter/config/run_config.hpp"
#include "perimeter/config/sensing_config.hpp"
#include "perimeter/config/spacing_config.hpp"
#include "perimeter/config/surveillance_config.hpp"
#include "perimeter/control/controller.hpp"
#include "perimeter/curve/curve.hpp"
#include "perimeter/curve/arc_length.hpp"
#include "perimeter/curve/curve_sampling.hpp"

namespace perimeter::io {

/// The `curve:` section: a preset, or expressions (DESIGN.md grammar).
struct CurveSpec {
  std::string preset;  ///< "paper", or empty for expressions
  curve::PaperCurveParams paper;
  std::string alpha1;  ///< expression in x, y
  std::string phi;     ///< expression in x, y; alpha2 = sigma z - phi
  double sigma = 1.0;
  double scale = 1.0;  ///< `scale:` the curve is scale * Gamma (curve::scale_curve)
};

/// A fully resolved scenario: defaults applied, generators expanded,
/// validated. Build with load_scenario_file() or parse_scenario().
struct Scenario {
  std::string source;  ///< file name (or "<default>") used in messages
  std::string name;    ///< optional `name:`; else the file's stem
  CurveSpec curve_spec;
  curve::Curve curve = curve::make_paper_curve();  ///< built from curve_spec
  control::TeamParams team;
  control::RobotParams defaults;
  std::vector<config::RobotSpec> robots;
  std::vector<int> robot_lines;  ///< source line of each robot (0: generated)
  config::Model model = config::Model::kinematic;  ///< `simulation.model`
  config::SimulationConfig simulation;  ///< quadrotor: dt = 1 / pipeline.control_rate
  config::VehicleConfig vehicle;        ///< `vehicle:` (model quadrotor only)
  config::PipelineConfig pipeline;      ///< `pipeline:` (model quadrotor only)
  config::SensingConfig sensing;        ///< `sensing:` (default: exact detection; seed: simulation.seed)
  config::FlightConfig flight;          ///< `flight:` (docs/flying.md; enabled only when given)
  config::SpacingConfig spacing;        ///< `spacing:` (default: off, the paper's controller; docs/spacing.md)
  /// The arc length whose phase the spacing law uses (Gamma's longest
  /// closed loop in spacing.box, or where curve::locate_gamma finds it):
  /// only when spacing.enabled.
  std::optional<curve::ArcLength> spacing_arc;
  std::vector<config::RobotFailure> failures;  ///< `failures:` (default: none), in the file's order
  config::SurveillanceConfig surveillance;  ///< `surveillance:` (idle-time metrics; docs/run_folder.md)
  std::uint64_t seed = 1;
  std::vector<std::string> warnings;  ///< guarantees of the paper this scenario voids
  /// Defaults the reader chose from the scenario itself, in words (e.g.
  /// spacing.nominal_speed lowered near the capacity bound: docs/spacing.md).
  std::vector<std::string> notes;
};

/// Reads, validates and resolves a scenario file. Throws perimeter::InputError
/// whose message names the file, line and field and what was expected.
Scenario load_scenario_file(const std::string& path);

/// The same from YAML text; `source` names it in messages.
Scenario parse_scenario(const std::string& yaml_text, const std::string& source);

/// What is wrong with `name` as a scenario name ("" when nothing): it
/// becomes a folder name, runs/<name>-<date>-<time>/, so it must be one
/// path component of printable characters that never leaves runs/ (at most
/// 200 bytes of valid UTF-8, no '/', '\\', control characters or '..').
std::string scenario_name_problem(const std::string& name);

/// The built-in default: the paper's curve with six robots (README).
const std::string& default_scenario_yaml();

/// How much of a resolved scenario to_yaml() writes.
enum class WriteStyle {
  /// Every value the run uses, numbers with round-trip precision (%.17g):
  /// a run folder's scenario.yaml, whose bytes the digests pin.
  full,
  /// Only what differs from what the reader chooses without it (required
  /// keys always), numbers in their shortest exact form (0.2, not
  /// 0.20000000000000001): a file a person reads (`perimeter fit`).
  minimal,
};

/// The resolved scenario as YAML that parse_scenario() reads back to the
/// same scenario, in either style. The keys and checks of every scalar
/// field come from one list (io/scenario_fields.hpp).
std::string to_yaml(const Scenario& scenario, WriteStyle style = WriteStyle::full);

/// to_yaml() written to a stream, the robot list a block at a time (a
/// 10^6-robot team is never held as one string).
void write_yaml(std::ostream& os, const Scenario& scenario, WriteStyle style = WriteStyle::full);

/// The full form as JSON: the same keys, nesting and values as to_yaml()
/// (Python's Scenario.to_dict(); parse_scenario() reads it back, JSON being
/// YAML).
std::string to_json(const Scenario& scenario);

/// "noise 0.02 m, dropout 0.1, delay 0.04 s, rate 25 Hz, model gaussian, seed 3": the
/// sensing section in words, for warnings.
std::string sensing_summary(const config::SensingConfig& sensing);

/// Rejects bodies that overlap (Delta_ij <= r_i + r_j), in time linear in
/// N. `lines[i]` (when not 0) is robot i's source line, for the message.
void check_no_overlap(const std::vector<config::RobotSpec>& robots, const std::string& source,
                      const std::vector<int>& lines);

}  // namespace perimeter::io
