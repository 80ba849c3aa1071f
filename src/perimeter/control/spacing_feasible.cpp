// SPDX-License-Identifier: MIT
#include "perimeter/control/spacing_feasible.hpp"

#include <algorithm>
#include <cstdint>
#include <vector>

#include "perimeter/core/spatial_hash.hpp"

namespace perimeter::control {

namespace {

// A position on the loop: segment k (points[k] to points[k + 1 mod m]) at
// fraction t, and the unwrapped arc length from the walk's start.
struct LoopPos {
  std::size_t k = 0;
  double t = 0.0;
  double s = 0.0;
};

// The first point past `from` along the loop (a polyline) that is d away
// from P(from), found exactly: the walk leaves the ball of radius d about
// P(from) on the first segment whose far end is outside it, at the larger
// root of |A + t (B - A) - p|^2 = d^2 (it enters the segment inside the
// ball). O(segments walked).
LoopPos chord_step(const curve::ArcLength& arc, const LoopPos& from, double d) {
  const std::vector<Vec3>& pts = arc.points();
  const std::size_t m = pts.size();
  const Vec3 p = pts[from.k] + from.t * (pts[(from.k + 1) % m] - pts[from.k]);
  LoopPos at = from;
  for (std::size_t visited = 0; visited <= m; ++visited) {
    const Vec3& A = pts[at.k];
    const Vec3& B = pts[(at.k + 1) % m];
    const Vec3 e = B - A;
    const double len = e.norm();
    if ((B - p).norm() >= d && len > 0.0) {
      // |A - p + t e|^2 = d^2: e.e t^2 + 2 (A - p).e t + |A - p|^2 - d^2 = 0
      const Vec3 w = A - p;
      const double qa = e.squaredNorm(), qb = 2.0 * w.dot(e), qc = w.squaredNorm() - d * d;
      const double disc = std::max(0.0, qb * qb - 4.0 * qa * qc);
      const double t = std::clamp((-qb + std::sqrt(disc)) / (2.0 * qa), at.t, 1.0);
      at.s += (t - at.t) * len;
      at.t = t;
      return at;
    }
    at.s += (1.0 - at.t) * len;
    at.t = 0.0;
    at.k = (at.k + 1) % m;
  }
  at.s = from.s + arc.length();  // the loop never gets d away from p
  return at;
}

// N robots from s0 at equal chords d, with d found so that the N chords
// close the loop (bisection on d: the arc the N steps span grows with d,
// and chords are at most arcs, so d <= L / N).
void equal_chords(const curve::ArcLength& arc, double s0, std::size_t n, std::vector<Vec3>& q) {
  const double L = arc.length();
  const std::vector<double>& starts = arc.arc();
  LoopPos start;
  start.k = static_cast<std::size_t>(std::upper_bound(starts.begin(), starts.end(), s0) - starts.begin()) - 1;
  const double seg = (start.k + 1 < starts.size() ? starts[start.k + 1] : L) - starts[start.k];
  start.t = seg > 0.0 ? std::clamp((s0 - starts[start.k]) / seg, 0.0, 1.0) : 0.0;
  auto span = [&](double d) {
    LoopPos at = start;
    for (std::size_t k = 0; k < n && at.s < 2.0 * L; ++k) at = chord_step(arc, at, d);
    return at.s;
  };
  double lo = 0.0, hi = L / static_cast<double>(n);
  for (int it = 0; it < 48 && hi - lo > 1e-13 * hi; ++it) {
    const double mid = 0.5 * (lo + hi);
    (span(mid) < L ? lo : hi) = mid;
  }
  LoopPos at = start;
  const std::vector<Vec3>& pts = arc.points();
  for (std::size_t k = 0; k < n; ++k) {
    q[k] = pts[at.k] + at.t * (pts[(at.k + 1) % pts.size()] - pts[at.k]);
    at = chord_step(arc, at, lo);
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
