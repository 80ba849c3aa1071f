// SPDX-License-Identifier: MIT
// Planar polygon geometry for `perimeter fit`: simple polygons, the tour
// through unordered samples (2-opt), Douglas-Peucker simplification, and the
// kernel (half-plane clipping) that gives the fit its centre.
#include "perimeter/analysis/polygon.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <utility>

namespace perimeter::analysis::fit_detail {

namespace {

double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// Whether segments ab and cd share a point.
bool segments_touch(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a);
  const double d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on = [](const Vec2& p, const Vec2& q, const Vec2& r) {  // r on segment pq, given collinear
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) && std::min(p.y(), q.y()) <= r.y() &&
           r.y() <= std::max(p.y(), q.y());
  };
  return (d1 == 0 && on(a, b, c)) || (d2 == 0 && on(a, b, d)) || (d3 == 0 && on(c, d, a)) || (d4 == 0 && on(c, d, b));
}

}  // namespace

// A closed polygon through pts in `order` is simple: no two non-adjacent edges touch.
bool is_simple(const std::vector<Vec2>& p, const std::vector<std::size_t>& order, std::size_t* ea,
               std::size_t* eb) {
  const std::size_t n = order.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 &a = p[order[i]], &b = p[order[(i + 1) % n]];
    const Vec2 lo = a.cwiseMin(b), hi = a.cwiseMax(b);
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      const Vec2 &c = p[order[j]], &d = p[order[(j + 1) % n]];
      if (std::max(c.x(), d.x()) < lo.x() || std::min(c.x(), d.x()) > hi.x() || std::max(c.y(), d.y()) < lo.y() ||
          std::min(c.y(), d.y()) > hi.y())
        continue;
      if (segments_touch(a, b, c, d)) {
        if (ea) *ea = i;
        if (eb) *eb = j;
        return false;
      }
    }
  }
  return true;
}

// Nearest-neighbour tour, then 2-opt until no exchange shortens it (a
// 2-opt-optimal Euclidean tour has no crossing edges).
std::vector<std::size_t> tour(const std::vector<Vec2>& p) {
  const std::size_t n = p.size();
  std::vector<std::size_t> t{0};
  std::vector<char> used(n, 0);
  used[0] = 1;
  for (std::size_t k = 1; k < n; ++k) {
    const Vec2& a = p[t.back()];
    std::size_t best = n;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < n; ++j)
      if (!used[j] && (p[j] - a).squaredNorm() < bd) { bd = (p[j] - a).squaredNorm(); best = j; }
    used[best] = 1;
    t.push_back(best);
  }
  auto d = [&](std::size_t i, std::size_t j) { return (p[t[i]] - p[t[j]]).norm(); };
  for (int pass = 0; pass < 200; ++pass) {
    bool improved = false;
    for (std::size_t i = 0; i + 2 < n; ++i) {
      for (std::size_t j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;
        const std::size_t jn = (j + 1) % n;
        const double delta = d(i, j) + d(i + 1, jn) - d(i, i + 1) - d(j, jn);
        if (delta < -1e-12 * (d(i, i + 1) + d(j, jn))) {
          std::reverse(t.begin() + static_cast<std::ptrdiff_t>(i + 1), t.begin() + static_cast<std::ptrdiff_t>(j + 1));
          improved = true;
        }
      }
    }
    if (!improved) break;
  }
  return t;
}

double signed_area(const std::vector<Vec2>& p, const std::vector<std::size_t>& order) {
  double a = 0.0;
  for (std::size_t i = 0; i < order.size(); ++i) a += cross2(p[order[i]], p[order[(i + 1) % order.size()]]);
  return 0.5 * a;
}

// Douglas-Peucker on the closed polygon: indices into `order` that are kept.
std::vector<std::size_t> simplify(const std::vector<Vec2>& p, const std::vector<std::size_t>& order, double tol) {
  const std::size_t n = order.size();
  std::size_t far = 0;
  double fd = -1;
  for (std::size_t i = 0; i < n; ++i)
    if ((p[order[i]] - p[order[0]]).squaredNorm() > fd) { fd = (p[order[i]] - p[order[0]]).squaredNorm(); far = i; }
  std::vector<char> keep(n, 0);
  keep[0] = keep[far] = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, far}, {far, n}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b <= a + 1) continue;
    const Vec2 pa = p[order[a]], pb = p[order[b % n]];
    const Vec2 e = pb - pa;
    const double el = e.norm();
    std::size_t best = a;
    double bd = -1;
    for (std::size_t i = a + 1; i < b; ++i) {
      const Vec2 q = p[order[i]] - pa;
      const double dist = el > 0 ? std::abs(cross2(e, q)) / el : q.norm();
      if (dist > bd) { bd = dist; best = i; }
    }
    if (bd > tol) {
      keep[best] = 1;
      stack.push_back({a, best});
      stack.push_back({best, b});
    }
  }
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) out.push_back(i);
  return out;
}

namespace {

// Convex polygon clipped to {n . x >= b}.
std::vector<Vec2> clip(const std::vector<Vec2>& P, const Vec2& nrm, double b) {
  std::vector<Vec2> out;
  const std::size_t m = P.size();
  for (std::size_t i = 0; i < m; ++i) {
    const Vec2 &a = P[i], &c = P[(i + 1) % m];
    const double da = nrm.dot(a) - b, dc = nrm.dot(c) - b;
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (dc >= 0)) out.push_back(a + da / (da - dc) * (c - a));
  }
  return out;
}

}  // namespace

// The kernel shrunk by t: {x : n_e . x >= b_e + t for every edge}.
std::vector<Vec2> kernel(const std::vector<EdgeLine>& edges, const Vec2& lo, const Vec2& hi, double t) {
  std::vector<Vec2> K{{lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}};
  for (const auto& e : edges) {
    K = clip(K, e.n, e.b + t);
    if (K.size() < 3) return {};
  }
  return K;
}

Vec2 centroid(const std::vector<Vec2>& K) {
  double A = 0;
  Vec2 c(0, 0);
  for (std::size_t i = 0; i < K.size(); ++i) {
    const Vec2 &a = K[i], &b = K[(i + 1) % K.size()];
    const double w = cross2(a, b);
    A += w;
    c += w * (a + b);
  }
  if (std::abs(A) < 1e-300) {
    Vec2 m(0, 0);
    for (const auto& k : K) m += k;
    return m / static_cast<double>(K.size());
  }
  return c / (3.0 * A);
}

}  // namespace perimeter::analysis::fit_detail
