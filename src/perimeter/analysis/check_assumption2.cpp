// SPDX-License-Identifier: MIT
// Assumption 2 in `perimeter check`: the critical points of alpha1 (grad alpha1
// = 0) in the region, found by Levenberg-Marquardt on |grad alpha1|^2 with the
// exact Hessian, classified (minimum, maximum, saddle, degenerate) and by their
// effect on the flow -grad(alpha1^2).
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "perimeter/analysis/check.hpp"

namespace perimeter::analysis {

std::vector<CriticalPoint> find_critical_points(const curve::PlanarFunction& f, const Region& r) {
  const Grid& G = r.grid;
  const double gscale = r.gamma.median_grad > 0 ? r.gamma.median_grad : 1.0;
  const double W = std::max(G.box.width(), G.box.height());
  // |grad|^2 on the nodes; seeds: its discrete local minima, plus a lattice.
  std::vector<double> g2(G.value.size());
  for (int j = 0; j <= G.ny; ++j) {
    for (int i = 0; i <= G.nx; ++i) {
      const Vec2 p = G.node(i, j);
      const curve::PlanarGrad g = f.eval_grad(p.x(), p.y());
      const double v = g.dx * g.dx + g.dy * g.dy;
      g2[static_cast<std::size_t>(j) * (G.nx + 1) + i] = std::isfinite(v) ? v : std::numeric_limits<double>::infinity();
    }
  }
  // alpha1 constant on the grid (grad = 0 at every node): one finding, not
  // a critical point per seed (issue 14: thousands of them).
  {
    double gmax = 0.0, vmax = 0.0;
    std::size_t finite = 0;
    for (std::size_t k = 0; k < g2.size(); ++k) {
      if (!std::isfinite(g2[k])) continue;
      ++finite;
      gmax = std::max(gmax, g2[k]);
      if (std::isfinite(G.value[k])) vmax = std::max(vmax, std::abs(G.value[k]));
    }
    if (finite > 0 && std::sqrt(gmax) * W <= 1e-12 * (1.0 + vmax)) {
      CriticalPoint c;
      c.p = Vec2(0.5 * (G.box.x0 + G.box.x1), 0.5 * (G.box.y0 + G.box.y1));
      c.alpha1 = f.eval_grad(c.p.x(), c.p.y()).value;
      c.kind = "constant";
      c.effect = "flat";
      c.in_B = true;
      c.points = static_cast<int>(std::min<std::size_t>(finite, 1u << 30));
      c.lo = Vec2(G.box.x0, G.box.y0);
      c.hi = Vec2(G.box.x1, G.box.y1);
      return {c};
    }
  }
  std::vector<Vec2> seeds;
  auto at = [&](int i, int j) { return g2[static_cast<std::size_t>(j) * (G.nx + 1) + i]; };
  for (int j = 1; j < G.ny; ++j) {
    for (int i = 1; i < G.nx; ++i) {
      const double v = at(i, j);
      if (!std::isfinite(v)) continue;
      bool lowest = true;
      for (int dj = -1; dj <= 1 && lowest; ++dj)
        for (int di = -1; di <= 1; ++di)
          if ((di || dj) && at(i + di, j + dj) < v) { lowest = false; break; }
      if (lowest) seeds.push_back(G.node(i, j));
    }
  }
  const int stride = std::max(1, std::max(G.nx, G.ny) / 24);
  for (int j = stride / 2; j <= G.ny; j += stride)
    for (int i = stride / 2; i <= G.nx; i += stride) seeds.push_back(G.node(i, j));
  if (seeds.size() > 6000) seeds.resize(6000);

  const double gtol = 1e-9 * gscale;
  std::vector<CriticalPoint> out;
  for (const Vec2& s : seeds) {
    Vec2 p = s;
    bool ok = false;
    double mu = 1e-12;
    for (int it = 0; it < 200; ++it) {
      const curve::PlanarHessian h = f.eval_hessian(p.x(), p.y());
      const Eigen::Vector2d g(h.dx, h.dy);
      if (!g.allFinite() || !std::isfinite(h.dxx + h.dxy + h.dyy)) break;
      if (g.norm() <= gtol) { ok = true; break; }
      Eigen::Matrix2d H;
      H << h.dxx, h.dxy, h.dxy, h.dyy;
      // Levenberg-Marquardt on |grad|^2 (a pure Newton step when H is well conditioned).
      const Eigen::Matrix2d A = H.transpose() * H + mu * (H.squaredNorm() + 1e-300) * Eigen::Matrix2d::Identity();
      Eigen::Vector2d d = -A.ldlt().solve(H.transpose() * g);
      if (!d.allFinite()) break;
      const double cap = 0.25 * W;
      if (d.norm() > cap) d *= cap / d.norm();
      const Vec2 q = p + d;
      const curve::PlanarGrad gq = f.eval_grad(q.x(), q.y());
      const double nq = std::hypot(gq.dx, gq.dy);
      if (std::isfinite(nq) && nq < g.norm()) { p = q; mu = std::max(mu * 0.1, 1e-15); }
      else { mu *= 10.0; if (mu > 1e8) break; }
      if (!G.box.contains(p)) break;
    }
    if (!ok || !G.box.contains(p)) continue;
    bool dup = false;
    for (const auto& c : out) dup = dup || (c.p - p).norm() < 0.5 * G.h;
    if (dup) continue;
    CriticalPoint c;
    c.p = p;
    const curve::PlanarHessian h = f.eval_hessian(p.x(), p.y());
    c.alpha1 = h.value;
    Eigen::Matrix2d H;
    H << h.dxx, h.dxy, h.dxy, h.dyy;
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(H);
    c.eig_min = es.eigenvalues()(0);
    c.eig_max = es.eigenvalues()(1);
    const double emax = std::max(std::abs(c.eig_min), std::abs(c.eig_max));
    const bool degenerate = !(std::min(std::abs(c.eig_min), std::abs(c.eig_max)) > 1e-6 * emax) || emax == 0.0;
    int sign = 0;  // +1 local min of alpha1, -1 local max, 0 saddle, 2 undetermined
    if (!degenerate) {
      sign = c.eig_min > 0 ? 1 : (c.eig_max < 0 ? -1 : 0);
      c.kind = sign == 1 ? "minimum" : sign == -1 ? "maximum" : "saddle";
    } else {
      // Degenerate Hessian: compare alpha1 on small circles around p.
      int above = 0, below = 0, total = 0;
      for (double rad : {0.25 * G.h, 0.05 * G.h}) {
        for (int k = 0; k < 24; ++k) {
          const double a = 2.0 * M_PI * (k + 0.5) / 24.0;
          const double v = f.eval_grad(p.x() + rad * std::cos(a), p.y() + rad * std::sin(a)).value - c.alpha1;
          ++total;
          if (v > 1e-14 * (1.0 + std::abs(c.alpha1))) ++above;
          else if (v < -1e-14 * (1.0 + std::abs(c.alpha1))) ++below;
        }
      }
      if (above == total) sign = 1;
      else if (below == total) sign = -1;
      else if (above > 0 && below > 0) sign = 0;
      else sign = 2;
      c.kind = sign == 1 ? "minimum (degenerate)" : sign == -1 ? "maximum (degenerate)" : sign == 0 ? "saddle (degenerate)" : "degenerate";
    }
    const double on_tol = 1e-9 * gscale * W;
    if (std::abs(c.alpha1) <= on_tol) c.effect = "on Gamma";
    else if (sign == 0) c.effect = "saddle";
    else if (sign == 2) c.effect = "flat";
    else {
      // alpha1^2 has a local minimum where alpha1 has a minimum with alpha1 > 0
      // or a maximum with alpha1 < 0: the flow of -grad(alpha1^2) is attracted.
      const bool attracting = (sign == 1 && c.alpha1 > 0) || (sign == -1 && c.alpha1 < 0);
      c.effect = attracting ? "attracting" : "repelling";
    }
    c.in_B = r.in_footprint(p) && c.alpha1 > r.C1 && c.alpha1 < r.C2;
    c.lo = c.hi = p;
    out.push_back(c);
  }
  std::sort(out.begin(), out.end(), [](const auto& a, const auto& b) {
    return a.p.x() != b.p.x() ? a.p.x() < b.p.x() : a.p.y() < b.p.y();
  });
  // Degenerate critical points connected at grid spacing are one set (a
  // ring, a curve of them): one entry, represented by its worst point.
  // Non-degenerate critical points are isolated (inverse function theorem)
  // and stay single.
  auto degenerate = [](const CriticalPoint& c) { return c.kind.find("degenerate") != std::string::npos; };
  auto rank = [](const CriticalPoint& c) {
    const int e = c.effect == "on Gamma" ? 5 : c.effect == "attracting" ? 4 : c.effect == "flat" ? 3 : c.effect == "saddle" ? 2 : 1;
    return 2 * e + (c.in_B ? 1 : 0);
  };
  const double link = 3.0 * G.h;
  std::vector<char> taken(out.size(), 0);
  std::vector<CriticalPoint> grouped;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (taken[i]) continue;
    taken[i] = 1;
    if (!degenerate(out[i])) { grouped.push_back(out[i]); continue; }
    std::vector<std::size_t> members{i};
    for (std::size_t q = 0; q < members.size(); ++q)
      for (std::size_t j = 0; j < out.size(); ++j)
        if (!taken[j] && degenerate(out[j]) && (out[j].p - out[members[q]].p).norm() <= link) {
          taken[j] = 1;
          members.push_back(j);
        }
    std::size_t worst = members[0];
    Vec2 lo = out[worst].p, hi = out[worst].p;
    for (const std::size_t m : members) {
      if (rank(out[m]) > rank(out[worst])) worst = m;
      lo = lo.cwiseMin(out[m].p);
      hi = hi.cwiseMax(out[m].p);
    }
    CriticalPoint c = out[worst];
    c.points = static_cast<int>(members.size());
    c.lo = lo;
    c.hi = hi;
    grouped.push_back(c);
  }
  return grouped;
}

}  // namespace perimeter::analysis
