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
// every ray (fit.hpp), so a bracket [lo, hi] with alpha1(lo) < 0 < alpha1(hi)
// and a safeguarded Newton find the one root. `guess` (> 0: the root on a
// nearby ray) starts Newton there; without one, the bracket is grown from
// [0, L] first. A Newton step outside the bracket is replaced by bisection
// (or, while no point with alpha1 > 0 is known, by doubling r).
double ray_root(const curve::PlanarFunction& a1, const Vec2& c, double L, double th, double guess) {
  const Vec2 d(std::cos(th), std::sin(th));
  double lo = 0.0, hi = std::numeric_limits<double>::infinity();
  double r = guess > 0.0 && std::isfinite(guess) ? guess : L;
  int doublings = 0;
  double last_step = std::numeric_limits<double>::infinity();
  for (int it = 0; it < 280; ++it) {
    const curve::PlanarGrad g = a1.eval_grad(c.x() + r * d.x(), c.y() + r * d.y());
    if (g.value == 0.0) return r;
    if (g.value < 0) lo = r; else hi = r;
    const double dr = g.dx * d.x() + g.dy * d.y();
    double rn = dr > 0 ? r - g.value / dr : std::numeric_limits<double>::quiet_NaN();
    if (!(rn > lo && rn < hi)) {
      if (std::isinf(hi)) {
        if (++doublings > 80) return r;  // no point with alpha1 > 0 within 2^80 L
        rn = 2.0 * std::max(r, L);
      } else {
        rn = 0.5 * (lo + hi);
      }
    }
    const double step = std::abs(rn - r);
    if (std::isfinite(hi) && (step <= 1e-15 * hi || hi - lo <= 1e-15 * hi)) return rn;
    // Newton converging quadratically (this step below 1e-3 of the last one
    // and below 1e-9 r): the error left after it is of order step^2 / r,
    // under 1e-18 r, so rn is the root to rounding.
    if (step <= 1e-9 * r && step <= 1e-3 * last_step) return rn;
    last_step = step;
    r = rn;
  }
  return r;
}

// The minimum of f on [a, b] by Brent's method (parabolic interpolation
// safeguarded by golden-section steps; Brent 1973, ch. 5), to an interval
// of about tol. Returns the abscissa; *fmin its value.
template <class F>
double brent_min(F&& f, double a, double b, double tol, double* fmin) {
  const double cg = 0.5 * (3.0 - std::sqrt(5.0));
  double x = a + cg * (b - a), w = x, v = x;
  double fx = f(x), fw = fx, fv = fx;
  double e = 0.0, dstep = 0.0;
  for (int it = 0; it < 100; ++it) {
    const double m = 0.5 * (a + b);
    const double tol1 = tol, tol2 = 2.0 * tol1;
    if (std::abs(x - m) <= tol2 - 0.5 * (b - a)) break;
    bool golden = true;
    if (std::abs(e) > tol1) {
      double r = (x - w) * (fx - fv), q = (x - v) * (fx - fw), p = (x - v) * q - (x - w) * r;
      q = 2.0 * (q - r);
      if (q > 0) p = -p; else q = -q;
      const double etemp = e;
      e = dstep;
      if (std::abs(p) < std::abs(0.5 * q * etemp) && p > q * (a - x) && p < q * (b - x)) {
        dstep = p / q;  // parabolic step
        const double u = x + dstep;
        if (u - a < tol2 || b - u < tol2) dstep = x < m ? tol1 : -tol1;
        golden = false;
      }
    }
    if (golden) {
      e = (x >= m ? a : b) - x;
      dstep = cg * e;
    }
    const double u = std::abs(dstep) >= tol1 ? x + dstep : x + (dstep > 0 ? tol1 : -tol1);
    const double fu = f(u);
    if (fu <= fx) {
      if (u >= x) a = x; else b = x;
      v = w; fv = fw; w = x; fw = fx; x = u; fx = fu;
    } else {
      if (u < x) a = u; else b = u;
      if (fu <= fw || w == x) { v = w; fv = fw; w = u; fw = fu; }
      else if (fu <= fv || v == x || v == w) { v = u; fv = fu; }
    }
  }
  *fmin = fx;
  return x;
}

Vec3 lift(const curve::PlanarFunction& phi, const Vec2& c, double r, double theta) {
  const double x = c.x() + r * std::cos(theta), y = c.y() + r * std::sin(theta);
  return {x, y, phi.eval_grad(x, y).value};  // eq. (2) with sigma = 1: z = Phi on alpha2 = 0
}

}  // namespace

Vec3 gamma_at(const curve::PlanarFunction& alpha1, const curve::PlanarFunction& phi, const Vec2& c, double scale,
              double theta) {
  return lift(phi, c, ray_root(alpha1, c, scale, theta, 0.0), theta);
}

namespace fit_detail {

Distances distances(const curve::PlanarFunction& a1, const curve::PlanarFunction& ph, const Frame& F,
                    const std::vector<SitePoint>& pts) {
  Distances D;
  const int M = static_cast<int>(std::clamp<std::size_t>(8 * pts.size(), 4096, 16384));
  // Each ray's root starts Newton from the previous ray's (a few evaluations
  // of alpha1 instead of a bracket grown from [0, L]).
  // From the third ray on, the guess is the line through the two previous
  // roots (an error of order h^2 instead of h: one Newton step fewer).
  std::vector<double> loop_r(static_cast<std::size_t>(M));
  for (int j = 0; j < M; ++j) {
    const double th = 2.0 * M_PI * j / M;
    const auto u = static_cast<std::size_t>(j);
    double guess = 0.0;
    if (j >= 2) guess = 2.0 * loop_r[u - 1] - loop_r[u - 2];
    if (!(guess > 0.5 * loop_r[u > 0 ? u - 1 : 0])) guess = j >= 1 ? loop_r[u - 1] : 0.0;
    loop_r[u] = ray_root(a1, F.c, F.L, th, guess);
    D.loop_th.push_back(th);
    D.loop.push_back(lift(ph, F.c, loop_r[u], th));
  }
  const double h = 2.0 * M_PI / M;
  for (const auto& sp : pts) {
    std::size_t best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < D.loop.size(); ++j) {
      const double v = (D.loop[j] - sp.p).squaredNorm();
      if (v < bd) { bd = v; best = j; }
    }
    // The nearest point on [theta_j - h, theta_j + h] (Brent), with exact
    // points of Gamma (each ray's root started from the nearest sampled ray's).
    const double r0 = loop_r[best];
    auto at = [&](double th) { return lift(ph, F.c, ray_root(a1, F.c, F.L, th, r0), th); };
    auto f = [&](double th) { return (at(th) - sp.p).squaredNorm(); };
    double fbest = 0.0;
    const double tb = brent_min(f, D.loop_th[best] - h, D.loop_th[best] + h, 1e-10 * h, &fbest);
    Vec3 q = at(tb);
    if (!(fbest <= bd)) q = D.loop[best];
    D.nearest.push_back(q);
    D.d.push_back((q - sp.p).norm());
  }
  return D;
}

}  // namespace fit_detail

}  // namespace perimeter::analysis
