// SPDX-License-Identifier: MIT
// The region of interest of `perimeter check`: the search box, Gamma traced in
// it, the region B of Assumption 1 and its footprint; and Gamma's geometry in
// 3D (its lifted length, eq. (2), and its self-distance).
#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <utility>

#include "perimeter/analysis/check.hpp"
#include "perimeter/analysis/check_internal.hpp"

namespace perimeter::analysis {

using namespace check_detail;

bool Region::in_footprint(const Vec2& p) const noexcept {
  if (!grid.box.contains(p)) return false;
  const int i = static_cast<int>(std::lround((p.x() - grid.box.x0) / grid.h));
  const int j = static_cast<int>(std::lround((p.y() - grid.box.y0) / grid.h));
  if (i < 0 || j < 0 || i > grid.nx || j > grid.ny) return false;
  return footprint[static_cast<std::size_t>(j) * (grid.nx + 1) + i] != 0;
}

bool Region::in_B(const curve::Curve& c, const Vec3& q) const noexcept {
  const curve::CurveSample s = c.evaluate(q);
  return s.alpha1 > C1 && s.alpha1 < C2 && s.alpha2 > D1 && s.alpha2 < D2 && in_footprint({q.x(), q.y()});
}

double lifted_length(const curve::Curve& c, const LevelComponent& comp) {
  double L = 0.0;
  const std::size_t n = comp.points.size();
  if (n < 2) return 0.0;
  Vec3 prev = lift(c, comp.points[0]);
  for (std::size_t k = 1; k <= n; ++k) {
    if (k == n && !comp.closed) break;
    const Vec3 q = lift(c, comp.points[k % n]);
    L += (q - prev).norm();
    prev = q;
  }
  return L;
}

Region find_region(const io::Scenario& sc, int cells) {
  const curve::Curve& c = sc.curve;
  const double d1 = 2.0 * sc.team.augmented_radius + sc.team.epsilon;
  Vec2 centre(0, 0);
  for (const auto& r : sc.robots) centre += Vec2(r.position.x(), r.position.y());
  centre /= static_cast<double>(sc.robots.size());
  double spread = 0.0;
  for (const auto& r : sc.robots) spread = std::max(spread, (Vec2(r.position.x(), r.position.y()) - centre).norm());
  double half = std::max(2.0 * spread + 2.0 * d1, 1.0);

  // Bounds of B from the starts (see Region).
  double a1_lo = 0, a1_hi = 0, a2_lo = 0, a2_hi = 0, a1_abs = 0, a2_abs = 0;
  for (const auto& r : sc.robots) {
    const curve::CurveSample s = c.evaluate(r.position);
    a1_lo = std::min(a1_lo, s.alpha1); a1_hi = std::max(a1_hi, s.alpha1);
    a2_lo = std::min(a2_lo, s.alpha2); a2_hi = std::max(a2_hi, s.alpha2);
    a1_abs = std::max(a1_abs, std::abs(s.alpha1)); a2_abs = std::max(a2_abs, std::abs(s.alpha2));
  }

  Region R;
  for (int grow = 0;; ++grow) {
    R = Region{};
    R.grow_steps = grow;
    R.box = {centre.x() - half, centre.y() - half, centre.x() + half, centre.y() + half};
    R.grid = sample_grid(c.alpha1(), R.box, std::min(cells + grow * cells / 2, 1200));
    R.box = R.grid.box;
    R.gamma = trace_level_set(c.alpha1(), R.grid);
    const double g = R.gamma.median_grad > 0 ? R.gamma.median_grad : 1.0;
    // Margins: 5% beyond the extreme start value on a side that holds starts;
    // on a side that holds none, alpha_k keeps its sign (it reaches 0 and
    // stays), so only one step's overshoot across 0: 2 v_max dt |grad|.
    const double step = 2.0 * sc.team.v_max * sc.simulation.dt;
    const double oC = std::max(step * g, 1e-9 * (1.0 + a1_abs));
    const double oD = std::max(step * (std::abs(c.sigma()) + 1.0), 1e-9 * (1.0 + a2_abs));
    R.C1 = a1_lo < 0 ? a1_lo - std::max(0.05 * a1_abs, oC) : -oC;
    R.C2 = a1_hi > 0 ? a1_hi + std::max(0.05 * a1_abs, oC) : oC;
    R.D1 = a2_lo < 0 ? a2_lo - std::max(0.05 * a2_abs, oD) : -oD;
    R.D2 = a2_hi > 0 ? a2_hi + std::max(0.05 * a2_abs, oD) : oD;
    // Footprint: flood fill of {C1 < alpha1 < C2} from the starts' nodes.
    const Grid& G = R.grid;
    R.footprint.assign(G.value.size(), 0);
    auto idx = [&](int i, int j) { return static_cast<std::size_t>(j) * (G.nx + 1) + i; };
    auto in_band = [&](int i, int j) { const double v = G.at(i, j); return std::isfinite(v) && v > R.C1 && v < R.C2; };
    std::deque<std::pair<int, int>> queue;
    for (const auto& r : sc.robots) {
      const int i0 = static_cast<int>(std::lround((r.position.x() - G.box.x0) / G.h));
      const int j0 = static_cast<int>(std::lround((r.position.y() - G.box.y0) / G.h));
      for (int dj = -2; dj <= 2; ++dj) {
        for (int di = -2; di <= 2; ++di) {
          const int i = i0 + di, j = j0 + dj;
          if (i < 0 || j < 0 || i > G.nx || j > G.ny || !in_band(i, j) || R.footprint[idx(i, j)]) continue;
          R.footprint[idx(i, j)] = 1;
          queue.emplace_back(i, j);
        }
      }
    }
    std::size_t count = 0;
    while (!queue.empty()) {
      const auto [i, j] = queue.front();
      queue.pop_front();
      ++count;
      if (i == 0 || j == 0 || i == G.nx || j == G.ny) R.footprint_bounded = false;
      const int di[4] = {1, -1, 0, 0}, dj[4] = {0, 0, 1, -1};
      for (int k = 0; k < 4; ++k) {
        const int a = i + di[k], b = j + dj[k];
        if (a < 0 || b < 0 || a > G.nx || b > G.ny || R.footprint[idx(a, b)] || !in_band(a, b)) continue;
        R.footprint[idx(a, b)] = 1;
        queue.emplace_back(a, b);
      }
    }
    R.footprint_area = static_cast<double>(count) * G.h * G.h;
    const bool open = std::any_of(R.gamma.components.begin(), R.gamma.components.end(),
                                  [](const LevelComponent& k) { return k.touches_box; });
    if ((!open && R.footprint_bounded) || grow >= 3) break;
    half *= 2.0;
  }
  return R;
}

SelfDistance gamma_self_distance(const std::vector<Vec3>& full, double min_arc) {
  SelfDistance out;
  // At most ~3000 points (the scan is quadratic); the minimum is then
  // refined on the full loop around the pair found.
  const std::size_t stride = std::max<std::size_t>(1, full.size() / 3000);
  std::vector<Vec3> loop;
  std::vector<std::size_t> src;
  for (std::size_t k = 0; k < full.size(); k += stride) { loop.push_back(full[k]); src.push_back(k); }
  const std::size_t n = loop.size();
  if (n < 8) return out;
  std::vector<double> s(n + 1, 0.0);  // arc length
  double seg_max = 0.0;
  for (std::size_t k = 0; k < n; ++k) {
    const double d = (loop[(k + 1) % n] - loop[k]).norm();
    s[k + 1] = s[k] + d;
    seg_max = std::max(seg_max, d);
  }
  const double L = s[n];
  if (!(L > 0.0) || !std::isfinite(L)) return out;
  auto arc = [&](std::size_t a, std::size_t b) {
    const double d = std::abs(s[b] - s[a]);
    return std::min(d, L - d);
  };
  std::vector<double> f(n);
  double best = std::numeric_limits<double>::infinity();
  std::size_t ba = 0, bb = 0;
  for (std::size_t a = 0; a < n; ++a) {
    for (std::size_t k = 0; k < n; ++k) f[k] = (loop[(a + k) % n] - loop[a]).norm();
    // Non-trivial local minima of the distance from a along the loop: the
    // chord there is normal to Gamma at the far end. The trivial minimum
    // (k = 0) and the monotone rise from it are skipped by the strict
    // test and the arc condition.
    for (std::size_t k = 2; k + 2 < n; ++k) {
      if (!(f[k] < f[k - 1] && f[k] <= f[k + 1])) continue;
      const std::size_t b = (a + k) % n;
      const double ab = arc(a, b);
      if (ab < std::max(4.0 * seg_max, min_arc) || !(f[k] < 0.98 * ab)) continue;
      // A double normal: a is also a local minimum of the distance from b.
      if ((loop[(a + 1) % n] - loop[b]).norm() < f[k] || (loop[(a + n - 1) % n] - loop[b]).norm() < f[k]) continue;
      if (f[k] < best) { best = f[k]; ba = a; bb = b; }
    }
  }
  if (!std::isfinite(best)) return out;
  // Refine on the full loop: nearest points around the pair.
  std::size_t fa = src[ba], fb = src[bb];
  const std::size_t m = full.size();
  auto sep = [&](std::size_t x, std::size_t y) { const std::size_t d = x > y ? x - y : y - x; return std::min(d, m - d); };
  const std::size_t min_sep = sep(fa, fb) / 2;  // the two ends stay on their branches
  // Double normals on the full loop near the subsampled one (the distance
  // is a local minimum from either end); only needed when subsampled.
  auto dn = [&](std::size_t x, std::size_t y) {
    const double d = (full[x] - full[y]).norm();
    return (full[(x + 1) % m] - full[y]).norm() >= d && (full[(x + m - 1) % m] - full[y]).norm() >= d &&
           (full[(y + 1) % m] - full[x]).norm() >= d && (full[(y + m - 1) % m] - full[x]).norm() >= d;
  };
  if (stride > 1) {
    const std::size_t w = 2 * stride + 2;
    double bd = std::numeric_limits<double>::infinity();
    std::size_t na = fa, nb = fb;
    for (std::size_t i = 0; i <= 2 * w; ++i)
      for (std::size_t j = 0; j <= 2 * w; ++j) {
        const std::size_t x = (fa + m - w + i) % m, y = (fb + m - w + j) % m;
        if (sep(x, y) < min_sep || !dn(x, y)) continue;
        const double d = (full[x] - full[y]).norm();
        if (d < bd) { bd = d; na = x; nb = y; }
      }
    fa = na; fb = nb;
  }
  out.found = true;
  out.a = full[fa];
  out.b = full[fb];
  out.distance = (out.a - out.b).norm();
  out.arc = arc(ba, bb);
  return out;
}

}  // namespace perimeter::analysis
