// SPDX-License-Identifier: MIT
#include "perimeter/control/spacing_feasible.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "perimeter/core/spatial_hash.hpp"

namespace perimeter::control {

namespace {

// The first s' past s along the loop with |P(s') - P(s)| = d (chord <= arc,
// so s' >= s + d): forward steps of d / 8 to bracket it, then bisection.
double chord_step(const curve::ArcLength& arc, double s, double d) {
  const Vec3 p = arc.point_at(s);
  double lo = s, hi = s + d;
  const double limit = s + arc.length();
  while ((arc.point_at(hi) - p).norm() < d) {
    lo = hi;
    hi += 0.125 * d;
    if (hi > limit) return limit;  // the loop never gets d away from p
  }
  for (int it = 0; it < 60 && hi - lo > 1e-12 * (1.0 + arc.length()); ++it) {
    const double m = 0.5 * (lo + hi);
    ((arc.point_at(m) - p).norm() < d ? lo : hi) = m;
  }
  return hi;
}

// N robots from s0 at equal chords d, with d found so that the N chords
// close the loop (bisection on d: the arc they span grows with d).
void equal_chords(const curve::ArcLength& arc, double s0, std::size_t n, std::vector<Vec3>& q) {
  const double L = arc.length();
  auto span = [&](double d) {
    double s = s0;
    for (std::size_t k = 0; k < n && s - s0 < 2.0 * L; ++k) s = chord_step(arc, s, d);
    return s - s0;
  };
  double lo = 0.0, hi = L / static_cast<double>(n);  // chords <= arcs: d <= L / N
  for (int it = 0; it < 48; ++it) {
    const double m = 0.5 * (lo + hi);
    (span(m) < L ? lo : hi) = m;
  }
  double s = s0;
  for (std::size_t k = 0; k < n; ++k) {
    q[k] = arc.point_at(s);
    s = chord_step(arc, s, lo);
  }
}

}  // namespace

EvenSpacingRho even_spacing_rho(const Controller& controller, const curve::ArcLength& arc,
                                std::span<const RobotParams> params, std::span<const RobotId> ids, int offsets,
                                EvenPlacement placement) {
  EvenSpacingRho r;
  const std::size_t n = params.size();
  if (n < 2 || ids.size() != n || offsets < 1) return r;
  const double L = arc.length();
  r.gap = L / static_cast<double>(n);
  double reach = 0.0;
  for (const RobotParams& p : params) reach = std::max(reach, p.sensing_radius);
  std::vector<Vec3> q(n), nb;
  std::vector<RobotId> nb_ids;
  std::vector<std::uint32_t> cand;
  spatial::NeighbourGrid grid;
  for (int o = 0; o < offsets; ++o) {
    const double s0 = r.gap * static_cast<double>(o) / static_cast<double>(offsets);
    if (placement == EvenPlacement::equal_chords) {
      equal_chords(arc, s0, n, q);
    } else {
      for (std::size_t k = 0; k < n; ++k) q[k] = arc.point_at(s0 + r.gap * static_cast<double>(k));
    }
    grid.build(q, reach);
    int slowed = 0;
    double worst = 1.0;
    for (std::size_t k = 0; k < n; ++k) {
      cand.clear();
      grid.candidates(k, cand);
      nb.clear();
      nb_ids.clear();
      for (const std::uint32_t j : cand) {
        nb.push_back(q[j]);
        nb_ids.push_back(ids[j]);
      }
      ControlOutput out;
      controller.compute(q[k], ids[k], params[k], nb, nb_ids, out);  // eq. (4), eq. (5) with Defs 1-6
      if (out.rho < 1.0) ++slowed;
      worst = std::min(worst, out.rho);
    }
    if (worst < r.min_rho) {
      r.min_rho = worst;
      r.slowed = slowed;
    }
  }
  return r;
}

}  // namespace perimeter::control
