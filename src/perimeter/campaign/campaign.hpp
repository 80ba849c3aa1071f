// SPDX-License-Identifier: MIT
#pragma once
// perimeter campaign (issue 13, item 5): Monte-Carlo scenarios generated
// from a campaign file, each checked (analysis::check_scenario) and run (the
// kinematic model), with a table, a summary with confidence intervals and a
// minimal reproducer of every scenario that check accepted and that failed.
// docs/campaign.md describes the file and the outputs.

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "perimeter/core/types.hpp"
#include "perimeter/io/scenario.hpp"
#include "perimeter/metrics/run_metrics.hpp"

namespace perimeter::campaign {

/// A number drawn uniformly from [lo, hi] (lo == hi: a constant).
struct Range {
  double lo = 0.0, hi = 0.0;
  bool constant() const noexcept { return lo == hi; }
};

/// One curve family with its parameter ranges (docs/campaign.md lists the
/// families and their parameters).
struct Family {
  std::string kind;  ///< ellipse, paper, cassini, superellipse, star, tilted
  double weight = 1.0;
  std::map<std::string, Range> params;  ///< every parameter of the kind, defaults filled in
};

/// How the robots start.
struct StartKind {
  std::string kind;  ///< random, ring, mirrored
  double weight = 1.0;
  Range band{0.15, 0.15};   ///< random, mirrored: radial offset, a fraction of Gamma's polar radius
  Range z_band{0.5, 0.5};   ///< random, mirrored: |z - z_Gamma| at most this [m]
  Range scale{1.0, 1.0};    ///< ring: the ring is Gamma scaled radially by this
};

struct CampaignSpec {
  std::string source;  ///< file name, for messages
  std::string name = "campaign";
  std::uint64_t seed = 1;
  std::size_t scenarios = 100;
  std::vector<Family> families;
  // team
  Range size_fraction{0.2, 1.1};  ///< N = round(f * capacity bound)
  int min_robots = 2;
  int max_robots = 40;
  Range radius{0.3, 0.3};            ///< r_i [m] (one value per scenario)
  Range augmented_factor{1.0, 1.0};  ///< r~ = factor * 2 r (Def. 2)
  Range epsilon{0.1, 0.1};           ///< [m]
  Range sensing_factor{1.08, 1.08};  ///< R = factor * (2 r~ + eps)
  std::vector<StartKind> starts;
  // control, simulation
  Range v_max{0.2, 0.2};
  std::vector<std::string> saturation{"clip"};
  Range dt{0.02, 0.02};
  Range duration{120.0, 120.0};
  // effort
  std::size_t check_pairs = 500;  ///< Assumption 3 samples of each check
  int reduce_runs = 12;           ///< simulation runs spent minimising one reproducer
};

/// Reads a campaign file (YAML). Throws perimeter::InputError naming the
/// file, line and field for unknown keys, wrong types, impossible ranges.
CampaignSpec parse_campaign(const std::string& yaml_text, const std::string& source);
CampaignSpec load_campaign_file(const std::string& path);

/// One generated scenario, before it is checked or run.
struct Generated {
  std::size_t index = 0;
  std::uint64_t seed = 0;  ///< this scenario's own seed (simulation.seed and check's seed)
  std::string family;
  std::string params;      ///< "a=4.1;b=2.3" (the family's drawn parameters)
  std::string start;       ///< random, ring, mirrored
  double size_fraction = 0.0;
  int planned = 0;         ///< round(size_fraction * capacity), at least min_robots
  int capacity_probe = 0;  ///< floor(L / (2 r~ + eps)) of the generator's own trace of Gamma
  bool symmetric = false;  ///< the curve is symmetric under the half turn (x, y) -> (-x, -y)
  // The drawn scenario values, as written in the file.
  std::string saturation;
  double v_max = 0, dt = 0, duration = 0, radius = 0, augmented_radius = 0, epsilon = 0, sensing_radius = 0;
  std::string yaml;        ///< the scenario file, as a user would write it
};

/// Generates scenario `index` of the campaign: a function of (spec, index)
/// only. Throws perimeter::InputError if it cannot be built.
Generated generate(const CampaignSpec& spec, std::size_t index);

/// What checking and running one scenario gave.
struct Row {
  Generated gen;
  std::size_t robots = 0;
  int capacity_bound = 0;       ///< CheckReport::capacity_bound (the arc bound floor(L / (2r~ + eps)))
  int convergence_bound = 0;    ///< CheckReport::capacity.bound: teams of >= this many do not converge
  std::string verdict;          ///< holds, caveats, fails (or "error")
  std::string first_fail;       ///< "group.name" of the first failing check
  std::string first_caveat;     ///< "group.name" of the first warning
  std::string fails;            ///< every failing check's id, ';'-separated

  /// Would check accept it from the assumptions alone, without its own
  /// simulations (theorem1.team, assumption3.pair_dynamics)?
  bool accepted_without_simulation() const;
  std::size_t collisions = 0;
  double min_clearance = 0.0;
  double min_distance = 0.0;
  bool converged = false;
  bool deadlock = false;
  double convergence_time = -1.0;  ///< -1: never
  double final_W = 0.0;
  std::string error;            ///< non-empty: the scenario could not be generated, checked or run
  std::string reproducer;       ///< file name under reproducers/, if one was written
  std::size_t reproducer_robots = 0;
  std::string failure;          ///< accepted and failed: "collision" or "no_convergence"
  // timing (not part of the deterministic outputs)
  double check_seconds = 0.0, sim_seconds = 0.0, reduce_seconds = 0.0;

  bool accepted() const noexcept { return verdict == "holds" || verdict == "caveats"; }
};

/// Minimal reproducer of an accepted failing run: the scenario with robots
/// removed while the same failure remains (bounded by spec.reduce_runs runs).
struct Reproducer {
  io::Scenario scenario;
  std::string failure;  ///< collision | no_convergence
};

/// The scenario with robots removed while the run still gives `failure`
/// ("collision" or "no_convergence"): for a collision the first colliding
/// pair alone, else every robot that collided; then robots dropped one at a
/// time (those not involved first), at most `budget` runs. Ids are kept.
/// `run` is the summary of the full scenario's run.
io::Scenario minimize(const io::Scenario& sc, const std::string& failure, const metrics::RunSummary& run, int budget);

/// Checks and runs one generated scenario; fills `repro` (when not null)
/// for an accepted failing one.
Row evaluate(const CampaignSpec& spec, const Generated& g, Reproducer* repro);

/// The failure of a run ("collision", "no_convergence" or ""), running the
/// scenario as `perimeter run` does (kinematic model, one thread).
std::string run_failure(const io::Scenario& sc, metrics::RunSummary* out = nullptr);

struct Result;

struct RunOptions {
  unsigned threads = 0;  ///< 0: one per hardware thread
  std::size_t scenarios = 0;  ///< 0: the spec's
  std::function<void(std::size_t done, std::size_t total)> progress;  ///< called from one thread at a time
  /// Every `checkpoint_every` finished scenarios (0: never), called with the
  /// scenarios 0 .. k-1 that are all finished (a partial Result: rows.size()
  /// < planned), from one thread at a time while the others keep running.
  std::size_t checkpoint_every = 0;
  std::function<void(const Result& prefix)> checkpoint;
};

struct Result {
  CampaignSpec spec;
  std::vector<Row> rows;
  std::vector<Reproducer> reproducers;  ///< by row, empty scenario when none (see Row::reproducer)
  double wall_seconds = 0.0;
  unsigned threads = 1;
  std::size_t planned = 0;  ///< scenarios asked for; rows.size() < planned in a checkpoint
};

Result run_campaign(const CampaignSpec& spec, const RunOptions& opt);

/// Writes DIR/campaign.csv, summary.json, summary.txt, reproducers/NNNNN.yaml
/// (all the same bytes for the same spec and seed on any thread count) and
/// DIR/timing.csv, timing.json (wall times, which are not).
/// With `scenario_files`, also DIR/scenarios/NNNNN.yaml: every generated
/// scenario as the file it was read from.
void write_outputs(const Result& r, const std::filesystem::path& dir, bool scenario_files = false);

std::string table_csv(const Result& r);
std::string summary_json(const Result& r);
std::string summary_text(const Result& r);

/// Wilson score interval for k successes out of n at 95% (z = 1.96).
struct Interval {
  double p = 0.0, lo = 0.0, hi = 1.0;
};
Interval wilson(std::size_t k, std::size_t n);

}  // namespace perimeter::campaign
