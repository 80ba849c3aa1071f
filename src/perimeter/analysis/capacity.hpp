// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "perimeter/analysis/check.hpp"
#include "perimeter/io/scenario.hpp"

namespace perimeter::analysis {

/// How many robots fit on Gamma (Lemma 2's N_max), two ways:
/// - geometry: L = length of Gamma (traced, lifted to 3D with z = Phi/sigma).
///   Robots on Gamma at pairwise distance >= d1 = 2r~ + eps need an arc of at
///   least the chord d1 between neighbours (arc >= chord), so
///   N <= floor(L / d1) (the arc bound). Placing robots greedily along Gamma
///   at chord distance d1 from every robot already placed (best of many
///   starting points) gives the chord packing, <= the arc bound: on a
///   curved Gamma a chord of d1 takes a little more than d1 of arc;
/// - simulation: for N around the bound, K seeded runs of the kinematic
///   swarm from random starts in B, each classified by the run summary.
struct CapacityOptions {
  int runs = 5;
  int n_min = 0, n_max = 0;  ///< 0: from chord bound - 1 to arc bound + 1
  double duration = 0.0;     ///< [s]; 0: the scenario's
  std::uint64_t seed = 1;
};

struct CapacityRow {
  int n = 0;
  double spacing = 0.0;  ///< packing_spacing(Gamma, n): the largest pairwise distance of n robots on Gamma [m]
  int runs = 0;
  int converged = 0;  ///< converged and circulating
  int slow = 0;       ///< neither converged nor deadlocked
  int deadlock = 0;
  int collisions = 0; ///< runs in which some bodies touched
  int no_start = 0;   ///< runs for which no random start could be placed
};

struct CapacityReport {
  std::string scenario;
  double length = 0.0;  ///< [m], 3D
  double d1 = 0.0;
  int arc_bound = 0;
  int chord_bound = 0;
  int bound = 0;        ///< convergence_bound(): teams of >= bound robots are predicted not to converge (check's capacity.team_size)
  double spacing_at_chord = 0.0;  ///< packing_spacing(Gamma, chord_bound) [m]
  double duration = 0.0;
  std::vector<CapacityRow> rows;
  double seconds = 0.0;
};

/// Greedy chord packing of robots at pairwise distance >= d on a closed
/// polyline (3D points, in order), best over `offsets` starting points:
/// each robot at the first point along the polyline (exactly, on its
/// segments) at distance >= d from every robot already placed, so a
/// waist where the branches pass closer than d is counted.
int chord_packing(const std::vector<Vec3>& loop, double d, int offsets = 64);

/// The largest pairwise distance at which the greedy chord packing places
/// n robots on the loop (bisection on d): n robots fit on Gamma at pairwise
/// distance d iff d <= packing_spacing(loop, n) (as far as the greedy sees).
double packing_spacing(const std::vector<Vec3>& loop, int n, int offsets = 64);

/// The convergence bound (docs/check.md): the smallest team predicted not
/// to converge. `chord` robots fit at pairwise distance >= 2r~ + eps; if
/// they cannot be spread at least kSpacingMargin (2r~ + eps) apart
/// (packing_spacing) the ring of robots, each yielding to the one ahead
/// (Def. 6), has almost no room to circulate and `chord` itself is
/// predicted not to converge; otherwise chord + 1 is the first that cannot.
/// A waist (Gamma's self-distance below 2r~ + eps) costs one robot more
/// (`waist` set).
inline constexpr double kSpacingMargin = 1.05;
int convergence_bound(const std::vector<Vec3>& loop, double d1, int chord, double* spacing = nullptr, bool* waist = nullptr);

/// N random starts in B at pairwise distance > 2r~ + eps (empty if not found).
std::vector<Vec3> random_starts(const io::Scenario& sc, const Region& r, int n, std::uint64_t seed);

CapacityReport estimate_capacity(const io::Scenario& sc, const CapacityOptions& opt = {});

std::string capacity_text(const CapacityReport& r);
std::string capacity_json(const CapacityReport& r);

}  // namespace perimeter::analysis
