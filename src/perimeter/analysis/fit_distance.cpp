// SPDX-License-Identifier: MIT
// Gamma of a fitted curve: its point on each ray from the centre (alpha1
// increases along every ray: one root), lifted to z = Phi (eq. (2)), and the
// distance of every sample to it.
#include "perimeter/analysis/fit_distance.hpp"

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>

namespace perimeter::analysis {

namespace {

// Root of alpha1 along the ray c + r (cos th, sin th): alpha1 increases along
// every ray (fit.hpp), so bracket and safeguarded Newton find the one root.
double ray_root(const curve::PlanarFunction& a1, const Vec2& c, double L, double th) {
  const Vec2 d(std::cos(th), std::sin(th));
  double lo = 0.0, hi = L;
  for (int i = 0; i < 80 && !(a1.eval_grad(c.x() + hi * d.x(), c.y() + hi * d.y()).value > 0); ++i) {
    lo = hi;
    hi *= 2.0;
  }
  double r = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    const curve::PlanarGrad g = a1.eval_grad(c.x() + r * d.x(), c.y() + r * d.y());
    if (g.value == 0.0) return r;
    if (g.value < 0) lo = r; else hi = r;
    const double dr = g.dx * d.x() + g.dy * d.y();
    double rn = dr > 0 ? r - g.value / dr : 0.5 * (lo + hi);
    if (!(rn > lo && rn < hi)) rn = 0.5 * (lo + hi);
    if (std::abs(rn - r) <= 1e-15 * hi || hi - lo <= 1e-15 * hi) return rn;
    r = rn;
  }
  return r;
}

}  // namespace

Vec3 gamma_at(const curve::PlanarFunction& alpha1, const curve::PlanarFunction& phi, const Vec2& c, double scale,
              double theta) {
  const double r = ray_root(alpha1, c, scale, theta);
  const double x = c.x() + r * std::cos(theta), y = c.y() + r * std::sin(theta);
  return {x, y, phi.eval_grad(x, y).value};  // eq. (2) with sigma = 1: z = Phi on alpha2 = 0
}

namespace fit_detail {

Distances distances(const curve::PlanarFunction& a1, const curve::PlanarFunction& ph, const Frame& F,
                    const std::vector<SitePoint>& pts) {
  Distances D;
  const int M = static_cast<int>(std::clamp<std::size_t>(8 * pts.size(), 4096, 16384));
  auto at = [&](double th) { return gamma_at(a1, ph, F.c, F.L, th); };
  for (int j = 0; j < M; ++j) {
    const double th = 2.0 * M_PI * j / M;
    D.loop_th.push_back(th);
    D.loop.push_back(at(th));
  }
  const double h = 2.0 * M_PI / M;
  for (const auto& sp : pts) {
    std::size_t best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < D.loop.size(); ++j) {
      const double v = (D.loop[j] - sp.p).squaredNorm();
      if (v < bd) { bd = v; best = j; }
    }
    // golden section on [theta_j - h, theta_j + h] with exact points of Gamma
    double a = D.loop_th[best] - h, b = D.loop_th[best] + h;
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = (at(x1) - sp.p).squaredNorm(), f2 = (at(x2) - sp.p).squaredNorm();
    for (int it = 0; it < 48; ++it) {
      if (f1 < f2) { b = x2; x2 = x1; f2 = f1; x1 = b - g * (b - a); f1 = (at(x1) - sp.p).squaredNorm(); }
      else { a = x1; x1 = x2; f1 = f2; x2 = a + g * (b - a); f2 = (at(x2) - sp.p).squaredNorm(); }
    }
    Vec3 q = at(0.5 * (a + b));
    if ((q - sp.p).squaredNorm() > bd) q = D.loop[best];
    D.nearest.push_back(q);
    D.d.push_back((q - sp.p).norm());
  }
  return D;
}

}  // namespace fit_detail

}  // namespace perimeter::analysis
