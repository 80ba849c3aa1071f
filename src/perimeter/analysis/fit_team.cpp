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

FitTeam make_fit_team(const FitResult& fit, const FitTeamParams& tp, const std::string& source) {
  FitTeam T;
  const double d1 = 2.0 * tp.team.augmented_radius + tp.team.epsilon;
  T.arc_bound = static_cast<int>(std::floor(fit.length / d1));
  T.chord_bound = chord_packing(fit.gamma, d1);
  int n = tp.robots;
  const bool fixed = n > 0;
  if (!fixed) n = std::clamp(static_cast<int>(std::floor(0.6 * T.arc_bound)), 1, std::max(1, T.chord_bound - 1));
  if (fixed && n > T.arc_bound)
    throw InputError(source + ": --robots " + std::to_string(n) + ": at most floor(L / (2 r~ + eps)) = " +
                     std::to_string(T.arc_bound) + " robots fit on Gamma (L = " + fmt(fit.length) + " m)");
  // The start curve: Gamma pushed out along the rays from c by `offset`, 0.5 m above.
  std::vector<Vec3> loop;
  std::vector<double> arc{0.0};
  for (const auto& g : fit.gamma) {
    const Vec2 d = (xy(g) - fit.centre).normalized();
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
    double dmin = std::numeric_limits<double>::infinity();
    for (std::size_t a = 0; a < s.size(); ++a)
      for (std::size_t b = a + 1; b < s.size(); ++b) dmin = std::min(dmin, (s[a] - s[b]).norm());
    if (dmin > 1.05 * d1) { T.starts = s; break; }
    if (fixed)
      throw InputError(source + ": --robots " + std::to_string(n) + ": evenly spaced starts " + fmt(tp.offset) +
                       " m outside Gamma come within " + fmt(dmin) + " m of each other (Assumption 1 (i) needs > 2 r~ + eps = " +
                       fmt(d1) + " m)");
  }
  if (T.starts.empty()) throw InputError(source + ": the curve is too short for a team (L = " + fmt(fit.length) + " m)");
  T.note = std::to_string(T.starts.size()) + " robot(s) " + fmt(tp.offset) +
           " m outside Gamma along the rays from the centre and 0.5 m above it, evenly spaced";
  // Travel: reach Gamma at a fraction of v_max (the tangential term shares
  // the speed), then settle (the example sites converge within 25 s from a
  // 1 m offset); at least 60 s.
  T.duration = tp.duration > 0 ? tp.duration : std::max(60.0, std::ceil(4.0 * (tp.offset + 0.5) / tp.team.v_max + 30.0));
  return T;
}

}  // namespace perimeter::analysis
