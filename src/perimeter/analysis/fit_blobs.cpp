// SPDX-License-Identifier: MIT
// `perimeter fit` for outlines that are not star-shaped (a U-shaped
// building): alpha1 as a sum of positive Gaussians over the enclosed area
// ("blobs"), Phi as Gaussians on the same centres. The form and why its
// critical points repel are in fit.hpp (FitResult) and docs/curve_tools.md;
// every candidate is checked with check's own Assumption 2 search before it
// is returned.
#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <utility>
#include <string>

#include "perimeter/analysis/check.hpp"
#include "perimeter/analysis/fit.hpp"
#include "perimeter/analysis/fit_internal.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/curve/expression_function.hpp"

namespace perimeter::analysis::fit_detail {

namespace {

// sigma / L tried, smoothest first; the first one that passes Assumption 2
// and the tolerance is kept.
constexpr double kSigmas[] = {0.3, 0.22, 0.16, 0.12, 0.09, 0.07, 0.055, 0.045};
constexpr double kSpacings[] = {1.25, 1.0};  // centre grid spacing / sigma, both tried at each width          // centre grid spacing / sigma
constexpr std::size_t kMaxCentres = 300;  // expression size and the NNLS's cost
constexpr double kBeta = 0.1;             // far-field growth beta |u|^2 (alpha1 -> +inf, no critical point far out)
constexpr double kOutlineWeight = 10.0;  // rows on the outline against the rows off it (weight 0.5)
constexpr double kStep = 0.4;             // F - (1 + beta |u|^2) at sigma / 2 inside (+) and outside (-) the outline

// Even-odd rule: q inside the closed polygon.
bool inside(const std::vector<Vec2>& poly, const Vec2& q) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 &a = poly[i], &b = poly[j];
    if ((a.y() > q.y()) != (b.y() > q.y()) && q.x() < (b.x() - a.x()) * (q.y() - a.y()) / (b.y() - a.y()) + a.x()) in = !in;
  }
  return in;
}

double distance_to_polygon(const std::vector<Vec2>& poly, const Vec2& q) {
  double d = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < poly.size(); ++i) {
    const Vec2 a = poly[i], b = poly[(i + 1) % poly.size()], ab = b - a;
    const double t = std::clamp((q - a).dot(ab) / std::max(ab.squaredNorm(), 1e-300), 0.0, 1.0);
    d = std::min(d, (a + t * ab - q).norm());
  }
  return d;
}

// min |A x - b|^2 subject to x >= 0 (Lawson and Hanson 1974, ch. 23), on the
// normal equations G = A^T A (small n: the centres), G_PP z = (A^T b)_P.
Eigen::VectorXd nnls(const Eigen::MatrixXd& G, const Eigen::VectorXd& Atb) {
  const Eigen::Index n = G.rows();
  Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
  std::vector<char> passive(static_cast<std::size_t>(n), 0);
  const double tol = 1e-12 * std::max(1.0, Atb.cwiseAbs().maxCoeff());
  auto solve_passive = [&](Eigen::VectorXd& z) {
    std::vector<Eigen::Index> P;
    for (Eigen::Index j = 0; j < n; ++j) if (passive[static_cast<std::size_t>(j)]) P.push_back(j);
    Eigen::MatrixXd Gp(P.size(), P.size());
    Eigen::VectorXd bp(P.size());
    for (std::size_t a = 0; a < P.size(); ++a) {
      bp[static_cast<Eigen::Index>(a)] = Atb[P[a]];
      for (std::size_t c = 0; c < P.size(); ++c) Gp(static_cast<Eigen::Index>(a), static_cast<Eigen::Index>(c)) = G(P[a], P[c]);
    }
    const Eigen::VectorXd zp = Gp.ldlt().solve(bp);
    z = Eigen::VectorXd::Zero(n);
    for (std::size_t a = 0; a < P.size(); ++a) z[P[a]] = zp[static_cast<Eigen::Index>(a)];
  };
  for (int outer = 0; outer < 3 * n + 10; ++outer) {
    const Eigen::VectorXd w = Atb - G * x;  // the negative gradient of the objective / 2
    Eigen::Index t = -1;
    double best = tol;
    for (Eigen::Index j = 0; j < n; ++j)
      if (!passive[static_cast<std::size_t>(j)] && w[j] > best) { best = w[j]; t = j; }
    if (t < 0) break;  // Kuhn-Tucker conditions hold
    passive[static_cast<std::size_t>(t)] = 1;
    for (int inner = 0; inner < 3 * n + 10; ++inner) {
      Eigen::VectorXd z;
      solve_passive(z);
      bool feasible = true;
      for (Eigen::Index j = 0; j < n; ++j) feasible = feasible && (!passive[static_cast<std::size_t>(j)] || z[j] > 0);
      if (feasible) { x = z; break; }
      double alpha = 1.0;
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && z[j] <= 0) alpha = std::min(alpha, x[j] / (x[j] - z[j]));
      x += alpha * (z - x);
      for (Eigen::Index j = 0; j < n; ++j)
        if (passive[static_cast<std::size_t>(j)] && x[j] <= tol) { passive[static_cast<std::size_t>(j)] = 0; x[j] = 0; }
    }
  }
  return x;
}

// t1+t2+...: a left-to-right chain, so that each c*Y_j becomes one fused
// multiply-add on the tape (at most one grid line's terms: a shallow tree).
std::string chain_sum(const std::vector<std::string>& terms) {
  if (terms.empty()) return "0";
  std::string s = terms[0];
  for (std::size_t k = 1; k < terms.size(); ++k) s += "+" + terms[k];
  return s;
}

// The centres lie on a grid (a_i, b_j), so each Gaussian is a product:
// sum_k c_k exp(-|u - c_k|^2 g) = sum_i X_i sum_j c_ij Y_j with
// X_i = exp(-(u - a_i)^2 g), Y_j = exp(-(v - b_j)^2 g): one exp per grid
// line instead of one per centre, and one fused multiply-add per centre
// (the expression's fixed scratch holds 512 values).
std::string gaussian_sum(const std::vector<Vec2>& centres, const std::vector<std::pair<int, int>>& cell,
                         const Eigen::VectorXd& coef, double g, const std::string& u, const std::string& v) {
  std::map<int, std::vector<std::size_t>> by_column;
  for (std::size_t k = 0; k < centres.size(); ++k)
    if (coef[static_cast<Eigen::Index>(k)] != 0.0) by_column[cell[k].first].push_back(k);
  std::vector<std::string> columns;
  for (const auto& [i, ks] : by_column) {
    std::vector<std::string> inner;
    for (std::size_t k : ks)
      inner.push_back(num(coef[static_cast<Eigen::Index>(k)]) + "*exp(-(" + v + "-(" + num(centres[k].y()) + "))^2*" + num(g) + ")");
    columns.push_back("exp(-(" + u + "-(" + num(centres[ks.front()].x()) + "))^2*" + num(g) + ")*(" + chain_sum(inner) + ")");
  }
  return "(" + chain_sum(columns) + ")";
}

struct Candidate {
  double sigma = 0;  // [L]
  std::vector<Vec2> centres;
  std::vector<std::pair<int, int>> cell;  // grid column and row of each centre
  Eigen::VectorXd w;
  std::string alpha1, phi;
  double kappa = 1;
  std::vector<Vec3> gamma;
  std::vector<double> d;
  std::vector<Vec3> nearest;
  double max_d = std::numeric_limits<double>::infinity();
  std::string why;  // empty: usable
  bool too_large = false;  // finer widths only grow it
};

}  // namespace

FitResult fit_blobs(const std::vector<SitePoint>& pts, const std::vector<std::size_t>& order, const FitParams& params,
                    const std::string& source, FitResult res) {
  const std::size_t n = pts.size();
  // The frame: u = (x - m) / L, m the point inside the outline farthest from
  // it (on a 64 x 64 grid over its box), L the samples' largest distance
  // from m. The bowl beta |u|^2 has its minimum at m, where the Gaussians
  // outweigh it: at the samples' mean, which may lie outside a C-shaped
  // outline, it would be a minimum of alpha1 > 0 (attracting).
  std::vector<Vec2> outline;  // counter-clockwise [m]
  for (std::size_t k = 0; k < n; ++k) outline.push_back(xy(pts[order[k]].p));
  Vec2 m = outline[0];
  {
    Vec2 blo = outline[0], bhi = outline[0];
    for (const auto& q : outline) { blo = blo.cwiseMin(q); bhi = bhi.cwiseMax(q); }
    double deepest = -1;
    for (int j = 0; j < 64; ++j)
      for (int i = 0; i < 64; ++i) {
        const Vec2 q(blo.x() + (i + 0.5) / 64 * (bhi.x() - blo.x()), blo.y() + (j + 0.5) / 64 * (bhi.y() - blo.y()));
        if (!inside(outline, q)) continue;
        const double d = distance_to_polygon(outline, q);
        if (d > deepest) { deepest = d; m = q; }
      }
  }
  double L = 0;
  for (const auto& s : pts) L = std::max(L, (xy(s.p) - m).norm());
  std::vector<Vec2> poly;  // counter-clockwise, in u
  for (const Vec2& q : outline) poly.push_back((q - m) / L);
  Vec2 lo = poly[0], hi = poly[0];
  for (const auto& q : poly) { lo = lo.cwiseMin(q); hi = hi.cwiseMax(q); }
  double zc = 0;
  for (const auto& s : pts) zc += s.p.z();
  zc /= static_cast<double>(n);
  double zspread = 0;
  for (const auto& s : pts) zspread = std::max(zspread, std::abs(s.p.z() - zc));
  const std::string U = "((x-(" + num(m.x()) + "))/" + num(L) + ")", V = "((y-(" + num(m.y()) + "))/" + num(L) + ")";

  auto build = [&](double sig, double spacing) {
    Candidate c;
    c.sigma = sig;
    const double h = spacing * sig;
    // Every node computed from its indices (the same x for a whole column: one X_i).
    for (int jy = 0; lo.y() + (jy + 0.5) * h < hi.y(); ++jy)
      for (int ix = 0; lo.x() + (ix + 0.5) * h < hi.x(); ++ix) {
        const Vec2 q(lo.x() + (ix + 0.5) * h, lo.y() + (jy + 0.5) * h);
        if (inside(poly, q)) { c.centres.push_back(q); c.cell.emplace_back(ix, jy); }
      }
    if (c.centres.size() < 3) { c.why = "fewer than 3 centres inside the outline"; return c; }
    if (c.centres.size() > kMaxCentres) { c.why = "more than " + std::to_string(kMaxCentres) + " centres"; return c; }
    const double g = 1.0 / (2.0 * sig * sig);
    // Rows: the outline resampled every sigma / 3 (F = 1 + beta |u|^2 on it,
    // weight kOutlineWeight) and the points sigma / 2 outside along its normal
    // (F = 1 + beta |u|^2 - kStep), where such a point is outside and no
    // nearer another stretch; the inside rows follow.
    std::vector<Vec2> at;
    std::vector<double> target, weight;
    const double ds = sig / 3.0;
    for (std::size_t k = 0; k < n; ++k) {
      const Vec2 a = poly[k], b = poly[(k + 1) % n], e = b - a;
      const double len = e.norm();
      if (!(len > 0)) continue;
      const Vec2 out(e.y() / len, -e.x() / len);  // counter-clockwise: outward normal
      const int pieces = std::max(1, static_cast<int>(std::ceil(len / ds)));
      for (int j = 0; j < pieces; ++j) {
        const Vec2 q = a + e * (static_cast<double>(j) / pieces);
        const double base = 1.0 + kBeta * q.squaredNorm();
        at.push_back(q);
        target.push_back(base);
        weight.push_back(kOutlineWeight);
        const Vec2 o = q + (0.5 * sig) * out;  // outside: F = 1 + beta |u|^2 - kStep
        if (inside(poly, o) || distance_to_polygon(poly, o) < 0.35 * sig) continue;
        at.push_back(o);
        target.push_back(1.0 + kBeta * o.squaredNorm() - kStep);
        weight.push_back(0.5);
      }
    }
    // Inside, on a grid of sigma / 2: F = 1 + beta |u|^2 + slope d, d the
    // distance to the outline, so alpha1 ~ -kappa slope d. The distance has
    // no local minimum inside (only maxima and saddles, on the medial axis),
    // so neither has the fitted -alpha1 where the fit follows it.
    const double slope = kStep / (0.5 * sig);
    for (double y = lo.y() + 0.25 * sig; y < hi.y(); y += 0.5 * sig)
      for (double x = lo.x() + 0.25 * sig; x < hi.x(); x += 0.5 * sig) {
        const Vec2 q(x, y);
        if (!inside(poly, q)) continue;
        at.push_back(q);
        target.push_back(1.0 + kBeta * q.squaredNorm() + slope * distance_to_polygon(poly, q));
        weight.push_back(0.5);
      }
    const auto nr = static_cast<Eigen::Index>(at.size()), nc = static_cast<Eigen::Index>(c.centres.size());
    Eigen::MatrixXd A(nr, nc);
    Eigen::VectorXd b(nr);
    for (Eigen::Index r = 0; r < nr; ++r) {
      const double sw = std::sqrt(weight[static_cast<std::size_t>(r)]);
      for (Eigen::Index k = 0; k < nc; ++k)
        A(r, k) = sw * std::exp(-(at[static_cast<std::size_t>(r)] - c.centres[static_cast<std::size_t>(k)]).squaredNorm() * g);
      b[r] = sw * target[static_cast<std::size_t>(r)];
    }
    Eigen::MatrixXd G = A.transpose() * A;
    G.diagonal().array() += 1e-8 * G.diagonal().mean() + params.smoothing;
    c.w = nnls(G, A.transpose() * b);
    // alpha1 = kappa (1 + beta |u|^2 - sum_k w_k exp(-|u - c_k|^2 g)); kappa below.
    const std::string core = "(1+" + num(kBeta) + "*(" + U + "^2+" + V + "^2)-" + gaussian_sum(c.centres, c.cell, c.w, g, U, V) + ")";
    const auto f0 = curve::make_expression_function(core);
    // Gamma: the level set on a grid over the outline's box grown by a third.
    Box box;
    const Vec2 pad = 0.34 * (hi - lo) + Vec2(sig, sig);
    box.x0 = m.x() + L * (lo.x() - pad.x());
    box.y0 = m.y() + L * (lo.y() - pad.y());
    box.x1 = m.x() + L * (hi.x() + pad.x());
    box.y1 = m.y() + L * (hi.y() + pad.y());
    Region reg;
    reg.box = box;
    reg.grid = sample_grid(*f0, box, std::clamp(static_cast<int>(12.0 / sig), 200, 400));
    reg.gamma = trace_level_set(*f0, reg.grid);
    reg.footprint.assign(reg.grid.value.size(), 1);  // every critical point in the box counts
    std::size_t closed = 0, open = 0, main = 0;
    for (std::size_t k = 0; k < reg.gamma.components.size(); ++k) {
      const auto& comp = reg.gamma.components[k];
      if (comp.closed) ++closed; else ++open;
      if (comp.length > reg.gamma.components[main].length) main = k;
    }
    if (closed != 1 || open != 0) {
      c.why = "alpha1 = 0 is " + std::to_string(closed) + " closed and " + std::to_string(open) + " open piece(s), not one loop";
      return c;
    }
    if (!(reg.gamma.min_grad > 1e-3 * reg.gamma.median_grad)) { c.why = "grad alpha1 nearly vanishes on Gamma"; return c; }
    for (const CriticalPoint& cp : find_critical_points(*f0, reg)) {
      if (cp.effect == "attracting" || cp.effect == "on Gamma" || cp.effect == "flat") {
        c.why = "alpha1 has a " + cp.kind + " at " + pt2(cp.p) + " (" + cp.effect + ", Assumption 2)";
        return c;
      }
    }
    // kappa: |grad alpha1| ~ 1 /m on Gamma (the median over the traced points).
    c.kappa = 1.0 / reg.gamma.median_grad;
    c.alpha1 = num(c.kappa) + "*" + core;
    const auto a1 = curve::make_expression_function(c.alpha1);
    std::vector<Vec2> loop = reg.gamma.components[main].points;
    double area = 0;
    for (std::size_t k = 0; k < loop.size(); ++k) {
      const Vec2 &p0 = loop[k], &p1 = loop[(k + 1) % loop.size()];
      area += p0.x() * p1.y() - p1.x() * p0.y();
    }
    if (area < 0) std::reverse(loop.begin(), loop.end());
    // Phi: zc, or zc + Gaussians on the same centres, least squares at the
    // samples' feet on Gamma (ridge-regularised: bounded between them).
    Eigen::VectorXd v = Eigen::VectorXd::Zero(nc);
    if (zspread > 1e-12 * (1.0 + L)) {
      Eigen::MatrixXd B(static_cast<Eigen::Index>(n), nc);
      Eigen::VectorXd y(static_cast<Eigen::Index>(n));
      for (std::size_t i = 0; i < n; ++i) {
        const Vec2 foot = (project_to_zero(*a1, xy(pts[i].p), sig * L) - m) / L;
        for (Eigen::Index k = 0; k < nc; ++k)
          B(static_cast<Eigen::Index>(i), k) = std::exp(-(foot - c.centres[static_cast<std::size_t>(k)]).squaredNorm() * g);
        y[static_cast<Eigen::Index>(i)] = pts[i].p.z() - zc;
      }
      Eigen::MatrixXd H = B.transpose() * B;
      H.diagonal().array() += 1e-6 * std::max(H.diagonal().mean(), 1e-300);
      v = H.ldlt().solve(B.transpose() * y);
    }
    c.phi = zspread > 1e-12 * (1.0 + L) ? num(zc) + "+" + gaussian_sum(c.centres, c.cell, v, g, U, V) : num(zc);
    const auto ph = curve::make_expression_function(c.phi);
    for (const Vec2& q : loop) c.gamma.emplace_back(q.x(), q.y(), ph->eval_grad(q.x(), q.y()).value);
    // Distances: the nearest point of the traced polyline (points on Gamma a
    // grid cell apart), projected onto alpha1 = 0 and lifted to z = Phi: a
    // point of Gamma itself, so each distance is attained (an upper bound
    // on the true one by at most the polyline's sagitta).
    c.max_d = 0;
    for (const auto& s : pts) {
      double best = std::numeric_limits<double>::infinity();
      Vec3 near = c.gamma[0];
      for (std::size_t k = 0; k < c.gamma.size(); ++k) {
        const Vec3 a = c.gamma[k], e = c.gamma[(k + 1) % c.gamma.size()] - a;
        const double t = std::clamp((s.p - a).dot(e) / std::max(e.squaredNorm(), 1e-300), 0.0, 1.0);
        const Vec3 q = a + t * e;
        const double d = (q - s.p).norm();
        if (d < best) { best = d; near = q; }
      }
      const Vec2 foot = project_to_zero(*a1, xy(near), sig * L);
      const Vec3 q(foot.x(), foot.y(), ph->eval_grad(foot.x(), foot.y()).value);
      c.d.push_back((q - s.p).norm());
      c.nearest.push_back(q);
      c.max_d = std::max(c.max_d, c.d.back());
    }
    return c;
  };

  // An expression over the compiler's fixed scratch (alpha1 or Phi): finer
  // widths only have more centres.
  auto build_or_refuse = [&](double sig, double spacing) {
    try {
      return build(sig, spacing);
    } catch (const curve::ExpressionError& e) {
      Candidate c;
      c.why = std::string("the expression is too large (") + e.reason() + ")";
      c.too_large = true;
      return c;
    }
  };
  Candidate best;
  std::string tried;
  bool stop = false;
  for (int wi = 0; wi < params.blob_widths && wi < static_cast<int>(std::size(kSigmas)); ++wi) {
    const double sig = kSigmas[wi];
    for (double spacing : kSpacings) {
      Candidate c = build_or_refuse(sig, spacing);
      const std::string at = "\n  sigma = " + fmt(sig * L) + " m, centres " + fmt(spacing, 3) + " sigma apart: ";
      if (!c.why.empty()) {
        tried += at + c.why;
        // Too many centres at the first spacing: every finer width has more.
        stop = (c.centres.size() > kMaxCentres || c.too_large) && spacing == kSpacings[0];
        if (stop) break;
        continue;
      }
      tried += at + "a sample " + fmt(c.max_d) + " m from Gamma";
      if (c.max_d < best.max_d) best = std::move(c);
      if (best.max_d <= params.tolerance) { stop = true; break; }
    }
    if (stop) break;
  }
  if (best.alpha1.empty())
    throw InputError(source + ": no sum of Gaussians over the enclosed area gives one closed Gamma with no attracting "
                     "critical point:" + tried);
  res.model = FitModel::blobs;
  res.alpha1 = best.alpha1;
  res.phi = best.phi;
  res.centre = m;
  res.scale = L;
  res.kappa = best.kappa;
  res.sigma = best.sigma * L;
  res.blobs = static_cast<int>(std::count_if(best.w.begin(), best.w.end(), [](double w) { return w > 0; }));
  res.gamma = best.gamma;
  res.distance = best.d;
  res.nearest = best.nearest;
  res.max_distance = best.max_d;
  double ss = 0;
  res.worst = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ss += best.d[i] * best.d[i];
    if (best.d[i] > best.d[res.worst]) res.worst = i;
  }
  res.rms_distance = std::sqrt(ss / static_cast<double>(n));
  res.within_tolerance = best.max_d <= params.tolerance;
  res.length = 0;
  for (std::size_t j = 0; j < res.gamma.size(); ++j) res.length += (res.gamma[(j + 1) % res.gamma.size()] - res.gamma[j]).norm();
  if (!tried.empty()) res.notes.push_back("widths tried:" + tried);
  res.notes.push_back("blob model: alpha1 is " + std::to_string(res.blobs) + " Gaussians of sigma = " + fmt(res.sigma) +
                      " m over the enclosed area (the smoothest of the widths tried that gives one loop and no attracting "
                      "critical point" + (res.within_tolerance ? " within the tolerance)" : "; none was within the tolerance)"));
  return res;
}

}  // namespace perimeter::analysis::fit_detail
