// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "perimeter/analysis/level_set.hpp"
#include "perimeter/core/types.hpp"
#include "perimeter/io/scenario.hpp"

namespace perimeter::analysis {

/// The region of interest of a scenario: a search box in xy around the
/// starts (grown until the traced curve and the region B fit inside it),
/// the curve Gamma traced there, and the region B of Assumption 1.
///
/// B = {C1 < alpha1 < C2, D1 < alpha2 < D2}: each robot's alpha1^2 and
/// alpha2^2 never increase under eq. (4) (the projections f keep
/// grad(a_k^2) . u <= 0), so alpha_k keeps its sign or reaches 0 and the
/// tightest invariant B is [min(0, min_i a_k(q_i)), max(0, max_i a_k(q_i))]
/// widened by a small margin. Only the connected pieces of
/// {C1 < alpha1 < C2} in xy that hold a start matter (the footprint).
struct Region {
  Box box;
  Grid grid;                  ///< alpha1 on the box
  LevelSet gamma;             ///< alpha1 = 0 in the box
  double C1 = 0, C2 = 0, D1 = 0, D2 = 0;
  std::vector<char> footprint;  ///< per grid node: in the xy footprint of B
  bool footprint_bounded = true;  ///< the footprint does not reach the box boundary
  double footprint_area = 0.0;    ///< [m^2]
  int grow_steps = 0;            ///< how many times the box was doubled

  bool in_footprint(const Vec2& p) const noexcept;
  /// q in B: alpha1, alpha2 inside the bounds and (x, y) in the footprint.
  bool in_B(const curve::Curve& c, const Vec3& q) const noexcept;
};

/// Builds the region of interest (grid of about `cells` cells per side).
Region find_region(const io::Scenario& sc, int cells = 400);

/// Length of a traced component lifted to 3D with z = Phi / sigma (eq. 2) [m].
double lifted_length(const curve::Curve& c, const LevelComponent& comp);

/// A finding's status: pass, warn (a caveat: the guarantee holds but
/// something limits it, docs/check.md lists them), fail.
enum class Status : std::uint8_t { pass, warn, fail };
const char* to_string(Status s);

/// The whole report's verdict (docs/check.md): every guarantee holds (exit
/// 0), holds with caveats (some finding warns, none fails: exit 3), fails
/// (exit 1). Bad input is exit 2 (never a report).
enum class Verdict : std::uint8_t { holds, caveats, fails };
const char* to_string(Verdict v);  ///< "holds", "holds_with_caveats", "fails"
int exit_code(Verdict v, bool strict = false) noexcept;  ///< 0, 3, 1; strict: caveats -> 1

/// Where a check failed, as data: the robots (ids, when the check
/// simulated some), their positions, the time [s] and the distance [m]
/// reached, the limit it was compared with.
struct CounterExample {
  std::vector<int> ids;
  std::vector<Vec3> positions;
  std::optional<double> time, distance, limit;
};

/// One verdict of `perimeter check`.
struct Finding {
  std::string group;    ///< "curve", "assumption1", "assumption2", "assumption3", "parameters", "capacity"
  std::string name;     ///< short id, e.g. "components"
  Status status = Status::pass;
  std::string message;  ///< what holds or does not, and where (coordinates)
  std::vector<Vec3> where;
  std::optional<CounterExample> counter_example;

  std::string id() const { return group + "." + name; }  ///< stable, e.g. "assumption3.pairs"
};

/// Gamma's self-distance: the shortest chord between two points of Gamma
/// that are on different branches (a double normal: the chord is a local
/// minimum of the distance along Gamma from either end, not the trivial
/// one at arc distance 0). A circle has none; a peanut its waist; an
/// ellipse its minor axis. Only pairs more than `min_arc` apart along
/// Gamma count (the shorter way round).
struct SelfDistance {
  bool found = false;
  double distance = 0.0;  ///< [m], 3D
  Vec3 a{0, 0, 0}, b{0, 0, 0};
  double arc = 0.0;       ///< arc length between a and b along Gamma (the shorter way) [m]
};
SelfDistance gamma_self_distance(const std::vector<Vec3>& loop, double min_arc = 0.0);

/// Speed of a robot alone on Gamma: |u| = |t| there (phi, lambda terms
/// vanish), so min(|t|, v_max) under clip and v_max under normalize.
struct CirculationSpeed {
  double min = 0.0, median = 0.0, v_max = 0.0;
  Vec3 where_min{0, 0, 0};
};

/// Capacity (Lemma 2's N_max) from Gamma's geometry: the greedy chord
/// packing at pairwise 3D distance >= 2r~ + eps (waists included: the
/// packing compares with every robot placed, not only the previous one).
/// A team of at least `bound` robots is predicted to deadlock.
struct CapacityEstimate {
  int arc_bound = 0;    ///< floor(L / (2r~ + eps))
  int chord_bound = 0;  ///< greedy chord packing
  int bound = 0;        ///< the convergence bound: teams of >= bound robots do not converge
};

/// The reachable region from the scenario's own starts: the team itself
/// and perturbed copies simulated.
struct RolloutSummary {
  bool skipped = false;
  std::string skipped_reason;
  int runs = 0, collided = 0, not_converged = 0, deadlocked = 0, errors = 0;
  double seconds = 0.0;
};

/// Sampled pairs (and both id orders) simulated with the real dynamics.
struct PairSimulation {
  std::size_t pairs = 0, groups = 0, runs = 0, collisions = 0, stuck = 0;  ///< groups: triples in a row on Gamma
  double duration = 0.0;  ///< [s] per run
};

/// A critical point of alpha1 (grad alpha1 = 0), Assumption 2.
struct CriticalPoint {
  Vec2 p{0, 0};
  double alpha1 = 0.0;
  double eig_min = 0.0, eig_max = 0.0;  ///< eigenvalues of the Hessian of alpha1
  std::string kind;    ///< "minimum", "maximum", "saddle", "degenerate"
  std::string effect;  ///< "repelling", "attracting", "saddle", "on Gamma", "flat"
  bool in_B = false;
  /// A set of degenerate critical points connected at grid spacing (a ring,
  /// a curve of them) is one entry: how many points, and their extent.
  int points = 1;
  Vec2 lo{0, 0}, hi{0, 0};
};

/// An Assumption 3 counter-example.
struct PairCase {
  Vec3 q1{0, 0, 0}, q2{0, 0, 0};  ///< q1 has priority (Lambda_q1q2 > Lambda_q2q1, or a tie decided for q1)
  Vec3 at{0, 0, 0};               ///< kappa where it failed
  std::string reason;
  double severity = 0.0;          ///< larger is worse
};

struct Assumption3Result {
  std::size_t pairs = 0;
  std::size_t holds = 0;      ///< pairs that separate to 2 r~ + eps without touching
  std::size_t handovers = 0;  ///< of those, pairs where (iii) fails literally and the priority passes to the other robot
  std::size_t ties = 0;       ///< pairs whose priority the positions do not decide (Lambda_12 = Lambda_21 within the tie band): examined in both orders
  std::vector<PairCase> worst;  ///< up to 5, worst first
  double fraction() const noexcept { return pairs ? static_cast<double>(holds) / static_cast<double>(pairs) : 1.0; }
};

struct CheckOptions {
  int grid_cells = 400;      ///< grid cells along the box's longer side
  std::size_t pairs = 2000;  ///< Assumption 3 samples
  std::uint64_t seed = 1;
  std::size_t sim_pairs = 64;       ///< pairs simulated with the real dynamics (each in both id orders); 0: none
  int rollout_copies = 3;           ///< perturbed copies of the team simulated besides the team itself
  std::size_t rollout_max_robots = 300;  ///< larger teams: no rollout (said so in the report)
};

struct CheckReport {
  std::string scenario;
  std::size_t robots = 0;
  Region region;
  std::vector<Finding> findings;
  std::vector<CriticalPoint> critical_points;
  Assumption3Result assumption3;
  double gamma_length = 0.0;      ///< 3D length of the main component [m]
  int capacity_bound = 0;         ///< floor(L / (2 r~ + eps))
  CapacityEstimate capacity;
  SelfDistance self_distance;
  CirculationSpeed speed;
  PairSimulation pair_simulation;
  RolloutSummary rollouts;
  double seconds = 0.0;

  bool ok() const noexcept;       ///< no failing finding
  int warnings() const noexcept;  ///< findings that warn (caveats)
  Verdict verdict() const noexcept;
};

/// Runs every check of `perimeter check` on a loaded scenario.
CheckReport check_scenario(const io::Scenario& sc, const CheckOptions& opt = {});

/// Critical points of alpha1 in the region (Newton on grad alpha1 = 0 with
/// the exact Hessian from many seeds, deduplicated, classified).
std::vector<CriticalPoint> find_critical_points(const curve::PlanarFunction& alpha1, const Region& r);

/// Assumption 3 on sampled pairs of B.
Assumption3Result check_assumption3(const io::Scenario& sc, const Region& r, std::size_t pairs, std::uint64_t seed);

std::string report_text(const CheckReport& r);
std::string report_json(const CheckReport& r);

}  // namespace perimeter::analysis
