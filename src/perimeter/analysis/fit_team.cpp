// SPDX-License-Identifier: MIT
// The team written beside a fitted curve: starts offset outside Gamma, evenly
// spaced in arc length, with pairwise distances > 2 r~ + eps (Assumption 1 (i)),
// within the capacity bounds of Gamma.
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "perimeter/analysis/capacity.hpp"
#include "perimeter/analysis/fit.hpp"
#include "perimeter/analysis/fit_internal.hpp"
#include "perimeter/core/error.hpp"

namespace perimeter::analysis {

using namespace fit_detail;

namespace {

/// Reach Gamma from `distance` away at a fraction of v_max (the tangential
/// term shares the speed), then settle (the example sites converge within
/// 25 s from a 1 m offset); at least 60 s.
double travel_duration(const FitTeamParams& tp, double distance) {
  if (tp.duration > 0) return tp.duration;
  return std::max(60.0, std::ceil(4.0 * distance / tp.team.v_max + 30.0));
}

/// The closest pair of `s` (indices a < b and their distance; d = inf for
/// fewer than two points): Assumption 1 (i)'s test of a team's starts.
struct ClosestPair {
  std::size_t a = 0, b = 0;
  double d = std::numeric_limits<double>::infinity();
};
ClosestPair closest_pair(const std::vector<Vec3>& s) {
  ClosestPair c;
  for (std::size_t a = 0; a < s.size(); ++a)
    for (std::size_t b = a + 1; b < s.size(); ++b)
      if (const double d = (s[a] - s[b]).norm(); d < c.d) c = {a, b, d};
  return c;
}

/// `fit --starts`: the given positions, checked against Assumption 1 (i)
/// (pairwise distances > 2 r~ + eps) and the capacity floor(L / (2 r~ + eps)).
FitTeam given_team(const FitResult& fit, const FitTeamParams& tp, FitTeam T, double d1, const std::string& source) {
  const std::string& from = tp.starts_source.empty() ? source : tp.starts_source;
  const int n = static_cast<int>(tp.starts.size());
  if (tp.robots > 0 && tp.robots != n)
    throw InputError(from + ": --robots " + std::to_string(tp.robots) + " but the starts file has " + std::to_string(n) +
                     " positions (give one or the other)");
  for (std::size_t a = 0; a < tp.starts.size(); ++a)
    if (!tp.starts[a].allFinite()) throw InputError(from + ": start " + std::to_string(a) + " is not finite");
  if (n > T.arc_bound)
    throw InputError(from + ": " + std::to_string(n) + " starts, but at most floor(L / (2 r~ + eps)) = " +
                     std::to_string(T.arc_bound) + " robots fit on Gamma (L = " + fmt(fit.length) + " m)");
  if (const ClosestPair c = closest_pair(tp.starts); !(c.d > d1))
    throw InputError(from + ": starts " + std::to_string(c.a) + " and " + std::to_string(c.b) + " are " + fmt(c.d) +
                     " m apart (Assumption 1 (i) needs more than 2 r~ + eps = " + fmt(d1) + " m)");
  // The longest way to Gamma: the farthest start from its nearest sample of Gamma.
  double farthest = 0.0;
  for (const Vec3& s : tp.starts) {
    double nearest = std::numeric_limits<double>::infinity();
    for (const Vec3& g : fit.gamma) nearest = std::min(nearest, (s - g).norm());
    farthest = std::max(farthest, nearest);
  }
  T.starts = tp.starts;
  T.given = true;
  T.note = std::to_string(n) + " robot(s) at the starts of " + from + " (at most " + fmt(farthest) + " m from Gamma)";
  T.duration = travel_duration(tp, farthest);
  return T;
}

}  // namespace

FitTeam make_fit_team(const FitResult& fit, const FitTeamParams& tp, const std::string& source) {
  FitTeam T;
  const double d1 = 2.0 * tp.team.augmented_radius + tp.team.epsilon;
  T.arc_bound = static_cast<int>(std::floor(fit.length / d1));
  T.chord_bound = chord_packing(fit.gamma, d1);
  if (!tp.starts.empty()) return given_team(fit, tp, std::move(T), d1, source);
  int n = tp.robots;
  const bool fixed = n > 0;
  if (!fixed) n = std::clamp(static_cast<int>(std::floor(0.6 * T.arc_bound)), 1, std::max(1, T.chord_bound - 1));
  if (fixed && n > T.arc_bound)
    throw InputError(source + ": --robots " + std::to_string(n) + ": at most floor(L / (2 r~ + eps)) = " +
                     std::to_string(T.arc_bound) + " robots fit on Gamma (L = " + fmt(fit.length) + " m)");
  // The start curve: Gamma pushed out by `offset`, 0.5 m above: along the
  // rays from c (polar), along Gamma's outward normal in xy (blobs: a ray
  // from one point can cross a U twice).
  std::vector<Vec3> loop;
  std::vector<double> arc{0.0};
  const std::size_t ng = fit.gamma.size();
  for (std::size_t j = 0; j < ng; ++j) {
    const Vec3& g = fit.gamma[j];
    const Vec2 t = xy(fit.gamma[(j + 1) % ng]) - xy(fit.gamma[(j + ng - 1) % ng]);  // counter-clockwise
    const Vec2 d = fit.model == FitModel::blobs ? Vec2(Vec2(t.y(), -t.x()).normalized())
                                                : Vec2((xy(g) - fit.centre).normalized());
    const Vec2 q = xy(g) + tp.offset * d;
    loop.emplace_back(q.x(), q.y(), g.z() + 0.5);
  }
  for (std::size_t j = 1; j <= loop.size(); ++j) arc.push_back(arc.back() + (loop[j % loop.size()] - loop[j - 1]).norm());
  const double total = arc.back();
  for (; n >= 1; --n) {
    std::vector<Vec3> s;
    std::size_t j = 0;
    for (int k = 0; k < n; ++k) {
      const double target = total * k / n;
      while (j + 1 < arc.size() && arc[j + 1] < target) ++j;
      const double f = (target - arc[j]) / std::max(arc[j + 1] - arc[j], 1e-300);
      s.push_back(loop[j] + f * (loop[(j + 1) % loop.size()] - loop[j]));
    }
    const double dmin = closest_pair(s).d;
    if (dmin > 1.05 * d1) { T.starts = s; break; }
    if (fixed)
      throw InputError(source + ": --robots " + std::to_string(n) + ": evenly spaced starts " + fmt(tp.offset) +
                       " m outside Gamma come within " + fmt(dmin) + " m of each other (Assumption 1 (i) needs > 2 r~ + eps = " +
                       fmt(d1) + " m)");
  }
  if (T.starts.empty()) throw InputError(source + ": the curve is too short for a team (L = " + fmt(fit.length) + " m)");
  T.note = std::to_string(T.starts.size()) + " robot(s) " + fmt(tp.offset) +
           (fit.model == FitModel::blobs ? " m outside Gamma along its normal and 0.5 m above it, evenly spaced"
                                 : " m outside Gamma along the rays from the centre and 0.5 m above it, evenly spaced");
  // Travel: reach Gamma at a fraction of v_max (the tangential term shares
  // the speed), then settle (the example sites converge within 25 s from a
  // 1 m offset); at least 60 s.
  T.duration = travel_duration(tp, tp.offset + 0.5);
  return T;
}

}  // namespace perimeter::analysis
