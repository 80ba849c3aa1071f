// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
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

enum class Status : std::uint8_t { pass, warn, fail };
const char* to_string(Status s);

/// One verdict of `perimeter check`.
struct Finding {
  std::string group;    ///< "curve", "assumption1", "assumption2", "assumption3", "parameters", "capacity"
  std::string name;     ///< short id, e.g. "components"
  Status status = Status::pass;
  std::string message;  ///< what holds or does not, and where (coordinates)
  std::vector<Vec3> where;
};

/// A critical point of alpha1 (grad alpha1 = 0), Assumption 2.
struct CriticalPoint {
  Vec2 p{0, 0};
  double alpha1 = 0.0;
  double eig_min = 0.0, eig_max = 0.0;  ///< eigenvalues of the Hessian of alpha1
  std::string kind;    ///< "minimum", "maximum", "saddle", "degenerate"
  std::string effect;  ///< "repelling", "attracting", "saddle", "on Gamma", "flat"
  bool in_B = false;
};

/// An Assumption 3 counter-example.
struct PairCase {
  Vec3 q1{0, 0, 0}, q2{0, 0, 0};  ///< q1 has priority (Lambda_q1q2 > Lambda_q2q1)
  Vec3 at{0, 0, 0};               ///< kappa where it failed
  std::string reason;
  double severity = 0.0;          ///< larger is worse
};

struct Assumption3Result {
  std::size_t pairs = 0;
  std::size_t holds = 0;      ///< pairs that separate to 2 r~ + eps without touching
  std::size_t handovers = 0;  ///< of those, pairs where (iii) fails literally and the priority passes to the other robot
  std::vector<PairCase> worst;  ///< up to 5, worst first
  double fraction() const noexcept { return pairs ? static_cast<double>(holds) / static_cast<double>(pairs) : 1.0; }
};

struct CheckOptions {
  int grid_cells = 400;      ///< grid cells along the box's longer side
  std::size_t pairs = 2000;  ///< Assumption 3 samples
  std::uint64_t seed = 1;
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
  double seconds = 0.0;

  bool ok() const noexcept;       ///< no failing finding
  int warnings() const noexcept;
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
