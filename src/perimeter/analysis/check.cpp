// SPDX-License-Identifier: MIT
#include "perimeter/analysis/check.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <deque>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "perimeter/analysis/capacity.hpp"
#include "perimeter/analysis/rollout.hpp"

namespace perimeter::analysis {

namespace {

// Never prints nan or inf as a figure (issue 14): a non-finite value is
// named as such.
std::string fmt(double v, int prec = 4) {
  if (std::isnan(v)) return "(not a number)";
  if (std::isinf(v)) return v > 0 ? "(+infinite)" : "(-infinite)";
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", prec, v);
  return b;
}
std::string pt(const Vec2& p) { return "(" + fmt(p.x()) + ", " + fmt(p.y()) + ")"; }
std::string pt(const Vec3& p) { return "(" + fmt(p.x()) + ", " + fmt(p.y()) + ", " + fmt(p.z()) + ")"; }

double max_radius(const io::Scenario& sc) {
  double m = 0.0;
  for (const auto& r : sc.robots) m = std::max(m, r.params.radius);
  return m;
}

// The two largest body radii: the worst r_i + r_j of Assumption 3 (i).
double worst_radius_sum(const io::Scenario& sc) {
  double a = 0.0, b = 0.0;
  for (const auto& r : sc.robots) {
    const double v = r.params.radius;
    if (v > a) { b = a; a = v; } else if (v > b) { b = v; }
  }
  return sc.robots.size() > 1 ? a + b : 2.0 * a;
}

Vec3 lift(const curve::Curve& c, const Vec2& p) {
  return {p.x(), p.y(), c.phi().eval_grad(p.x(), p.y()).value / c.sigma()};  // eq. (2): alpha2 = 0
}

}  // namespace

const char* to_string(Status s) {
  switch (s) {
    case Status::pass: return "pass";
    case Status::warn: return "warn";
    case Status::fail: return "FAIL";
  }
  return "?";
}

const char* to_string(Verdict v) {
  switch (v) {
    case Verdict::holds: return "holds";
    case Verdict::caveats: return "holds_with_caveats";
    case Verdict::fails: return "fails";
  }
  return "?";
}

int exit_code(Verdict v, bool strict) noexcept {
  switch (v) {
    case Verdict::holds: return 0;
    case Verdict::caveats: return strict ? 1 : 3;
    case Verdict::fails: return 1;
  }
  return 1;
}

Verdict CheckReport::verdict() const noexcept {
  if (!ok()) return Verdict::fails;
  return warnings() > 0 ? Verdict::caveats : Verdict::holds;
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

bool CheckReport::ok() const noexcept {
  return std::none_of(findings.begin(), findings.end(), [](const Finding& f) { return f.status == Status::fail; });
}
int CheckReport::warnings() const noexcept {
  return static_cast<int>(std::count_if(findings.begin(), findings.end(), [](const Finding& f) { return f.status == Status::warn; }));
}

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

Assumption3Result check_assumption3(const io::Scenario& sc, const Region& reg, std::size_t pairs, std::uint64_t seed) {
  const curve::Curve& c = sc.curve;
  const double rt = sc.team.augmented_radius;
  const double d0 = 2.0 * rt, d1 = d0 + sc.team.epsilon;
  const double rsum = worst_radius_sum(sc);
  const double tol = std::max(0.0, sc.team.priority_tolerance);
  const Grid& G = reg.grid;
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<std::size_t> nodes;
  for (std::size_t k = 0; k < reg.footprint.size(); ++k)
    if (reg.footprint[k]) nodes.push_back(k);
  std::vector<Vec2> curve_pts;
  for (const auto& comp : reg.gamma.components)
    for (const auto& p : comp.points)
      if (reg.in_footprint(p)) curve_pts.push_back(p);
  Assumption3Result res;
  if (nodes.empty()) return res;

  auto z_for = [&](const Vec2& p, double a2) { return (a2 + c.phi().eval_grad(p.x(), p.y()).value) / c.sigma(); };
  auto lam = [&](const Vec3& qi, const Vec3& qj, const Vec3& ti) { return (qi - qj).dot(ti); };  // Def. 6: Lambda_ij
  auto dir = [&](const Vec3& q, bool& okk) -> Vec3 {
    const Vec3 t = c.evaluate(q).tangent;
    const double n = t.norm();
    okk = std::isfinite(n) && n > 0.0;
    return okk ? Vec3(t / n) : Vec3(0, 0, 0);
  };
  const double ds = std::min(rt / 8.0, 0.05 * d1);
  const double s_max = 30.0 * d1;
  std::vector<Vec3> loop;
  if (!reg.gamma.components.empty())
    for (const auto& p : reg.gamma.components[0].points) loop.push_back(lift(c, p));
  // Pairs on Gamma: from every stride-th traced point a, each point where
  // the distance from a along the curve crosses 2 r~.
  std::vector<std::pair<Vec3, Vec3>> gamma_pairs;
  std::size_t next_gamma_pair = 0;
  if (loop.size() > 8) {
    const std::size_t stride = std::max<std::size_t>(1, loop.size() / std::max<std::size_t>(1, pairs / 8));
    for (std::size_t i = 0; i < loop.size(); i += stride) {
      const Vec3 a = loop[i];
      for (std::size_t j = 0; j < loop.size(); ++j) {
        const Vec3& p = loop[j];
        const Vec3& q = loop[(j + 1) % loop.size()];
        const double dp = (p - a).norm() - d0, dq = (q - a).norm() - d0;
        if ((dp < 0) != (dq < 0)) {
          const Vec3 b = p + dp / (dp - dq) * (q - p);
          gamma_pairs.emplace_back(a, a + d0 * (b - a).normalized());
        }
      }
    }
    // Interleave so that any prefix covers the whole curve.
    std::shuffle(gamma_pairs.begin(), gamma_pairs.end(), rng);
  }
  Vec3 pending(0, 0, 0);
  bool have_pending = false;
  std::vector<PairCase> fails;
  std::size_t attempts = 0;
  while (res.pairs < pairs && attempts < 50 * pairs) {
    ++attempts;
    have_pending = false;
    Vec3 q1;
    const bool near_curve = (attempts % 2 == 0) && !curve_pts.empty();
    if (attempts % 3 == 0 && !gamma_pairs.empty()) {
      // Both robots on Gamma, 2 r~ apart (where a converged team crowds),
      // enumerated along the traced curve.
      const auto& gp = gamma_pairs[next_gamma_pair++ % gamma_pairs.size()];
      q1 = gp.first;
      pending = gp.second;
      have_pending = true;
    } else if (near_curve) {
      const Vec2 p = curve_pts[static_cast<std::size_t>(U(rng) * static_cast<double>(curve_pts.size())) % curve_pts.size()];
      const Vec2 xy = p + d0 * Vec2(U(rng) - 0.5, U(rng) - 0.5);
      const double lo = std::max(reg.D1, -0.5 * d1 * std::abs(c.sigma())), hi = std::min(reg.D2, 0.5 * d1 * std::abs(c.sigma()));
      q1 = Vec3(xy.x(), xy.y(), z_for(xy, lo + U(rng) * (hi - lo)));
    } else {
      const std::size_t k = nodes[static_cast<std::size_t>(U(rng) * static_cast<double>(nodes.size())) % nodes.size()];
      const int i = static_cast<int>(k % (G.nx + 1)), j = static_cast<int>(k / (G.nx + 1));
      const Vec2 xy = G.node(i, j) + G.h * Vec2(U(rng) - 0.5, U(rng) - 0.5);
      q1 = Vec3(xy.x(), xy.y(), z_for(xy, reg.D1 + U(rng) * (reg.D2 - reg.D1)));
    }
    if (!reg.in_B(c, q1)) continue;
    // q2 at distance 2 r~ in a uniform direction.
    // Near Gamma, half the pairs side by side at one height (as on Gamma).
    const double uz = (near_curve && attempts % 4 == 0) ? 0.0 : 2.0 * U(rng) - 1.0, az = 2.0 * M_PI * U(rng);
    const double sxy = std::sqrt(std::max(0.0, 1.0 - uz * uz));
    Vec3 q2 = have_pending ? pending : Vec3(q1 + d0 * Vec3(sxy * std::cos(az), sxy * std::sin(az), uz));
    have_pending = false;
    if (!reg.in_B(c, q2)) continue;
    const Vec3 t1 = c.evaluate(q1).tangent, t2 = c.evaluate(q2).tangent;
    const double l12 = lam(q1, q2, t1), l21 = lam(q2, q1, t2);
    if (!std::isfinite(l12) || !std::isfinite(l21)) continue;
    // Def. 6 with the project's total order: within the tie band (exact
    // ties when priority_tolerance = 0) the lower id has priority, and the
    // positions do not say which robot has the lower id: such a pair is
    // examined in both orders.
    const double band = tol * 0.5 * (t1.norm() + t2.norm());
    const bool tied = std::abs(l12 - l21) <= band;
    if (l21 > l12) std::swap(q1, q2);  // q1: the one with priority (or either, on a tie)
    ++res.pairs;
    if (tied) ++res.ties;
    bool pair_holds = true, pair_handover = false;
    for (int order = 0; order < (tied ? 2 : 1); ++order) {
      const Vec3 first = order == 0 ? q1 : q2, second = order == 0 ? q2 : q1;
      // RK4 along the integral curve of t = grad a1 x grad a2 (arc length)
      // from the robot with priority while the other stays still (Fig. 3).
      // When the priority passes to the other robot ((iii) fails: the other
      // is ahead by more than the tie band) the roles swap, as the
      // controller would do (Def. 6), and the check goes on: the pair must
      // still separate to 2 r~ + eps without touching.
      Vec3 mover = first, fixed = second;
      Vec3 t_fixed = c.evaluate(second).tangent;
      std::string reason;
      Vec3 at = first;
      double severity = 0.0;
      bool escaped = false;
      int handovers = 0;
      for (double s = 0.0; s < s_max; s += ds) {
        bool o1, o2, o3, o4;
        Vec3& k = mover;
        const Vec3 k1 = dir(k, o1);
        const Vec3 k2 = dir(k + 0.5 * ds * k1, o2);
        const Vec3 k3 = dir(k + 0.5 * ds * k2, o3);
        const Vec3 k4 = dir(k + ds * k3, o4);
        if (!(o1 && o2 && o3 && o4)) {
          reason = "t = grad alpha1 x grad alpha2 vanishes: the robot with priority cannot move tangentially";
          at = k; severity = 1e3;
          break;
        }
        k += ds / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4);
        const double dist = (k - fixed).norm();
        if (dist <= rsum) {  // (i)
          reason = "(i) the integral curve of the robot with priority passes " + fmt(dist) +
                   " m from the other, not more than r_i + r_j = " + fmt(rsum);
          at = k; severity = 100.0 + (rsum - dist);
          break;
        }
        if (dist > d1) { escaped = true; break; }  // (ii)
        const Vec3 tk = c.evaluate(k).tangent;
        const double lk = lam(k, fixed, tk), lf = lam(fixed, k, t_fixed);
        if (lf > lk + tol * 0.5 * (tk.norm() + t_fixed.norm())) {  // (iii) fails: the other robot now has priority
          if (++handovers > 8) {
            reason = "(iii) the priority keeps passing between the two robots and they never separate";
            at = k; severity = 50.0;
            break;
          }
          std::swap(mover, fixed);
          t_fixed = tk;
        }
      }
      if (escaped) { pair_handover = pair_handover || handovers > 0; continue; }
      if (reason.empty()) {
        reason = "(ii) the integral curve never takes the robots farther than 2 r~ + eps apart (followed " + fmt(s_max) + " m)";
        at = mover; severity = 1.0;
      }
      if (tied) reason += " (a tie of Def. 6: this order is the one where this robot has the lower id)";
      fails.push_back(PairCase{first, second, at, reason, severity});
      pair_holds = false;
      break;
    }
    if (pair_holds) {
      ++res.holds;
      if (pair_handover) ++res.handovers;
    }
  }
  std::stable_sort(fails.begin(), fails.end(), [](const auto& a, const auto& b) { return a.severity > b.severity; });
  // Worst few, spread out (not five copies of one spot).
  for (const auto& f : fails) {
    bool near = false;
    for (const auto& w : res.worst) near = near || (w.q1 - f.q1).norm() < d0;
    if (!near) res.worst.push_back(f);
    if (res.worst.size() >= 5) break;
  }
  return res;
}

namespace {

std::string ids_s(int a, int b) { return "robots " + std::to_string(a) + " and " + std::to_string(b); }

// Pairs of starts for the pair simulations: both on Gamma 2r~ .. 2r~ + eps
// apart (a converged team's crowding), across a narrow waist arriving
// together, near Gamma and anywhere in B at 2r~ .. 2r~ + eps.
std::vector<std::pair<Vec3, Vec3>> sample_sim_pairs(const io::Scenario& sc, const Region& reg,
                                                    const std::vector<Vec3>& loop, const SelfDistance& sd,
                                                    std::size_t n, std::uint64_t seed) {
  const curve::Curve& c = sc.curve;
  const double d0 = 2.0 * sc.team.augmented_radius, eps = sc.team.epsilon, d1 = d0 + eps;
  const double rsum = worst_radius_sum(sc);
  std::mt19937_64 rng(seed ^ 0x5eedULL);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  std::vector<std::pair<Vec3, Vec3>> out;
  auto accept = [&](const Vec3& a, const Vec3& b) {
    if (out.size() >= n || !a.allFinite() || !b.allFinite() || !((a - b).norm() > rsum + 0.01)) return;
    if (!reg.in_B(c, a) || !reg.in_B(c, b)) return;
    out.emplace_back(a, b);
  };
  const std::size_t m = loop.size();
  const long M = static_cast<long>(m);
  auto wrap = [&](long v) { return static_cast<std::size_t>(((v % M) + M) % M); };
  // Along the loop from index a (direction dirn), the first point at 3D distance >= d.
  auto at_distance = [&](std::size_t a, double d, int dirn) -> std::optional<Vec3> {
    for (long k = 1; k < M; ++k) {
      const std::size_t i = wrap(static_cast<long>(a) + dirn * (k - 1)), j = wrap(static_cast<long>(a) + dirn * k);
      const double di = (loop[i] - loop[a]).norm() - d, dj = (loop[j] - loop[a]).norm() - d;
      if (dj >= 0 && di < 0) return Vec3(loop[i] + di / (di - dj) * (loop[j] - loop[i]));
    }
    return std::nullopt;
  };
  if (m > 8) {
    // Across a waist (branches closer than 2r~ + 2 eps): each robot upstream
    // of its end of the double normal, at equal and unequal arc offsets.
    if (sd.found && sd.distance < d1 + eps) {
      std::size_t ia = 0, ib = 0;
      for (std::size_t k = 0; k < m; ++k) {
        if ((loop[k] - sd.a).norm() < (loop[ia] - sd.a).norm()) ia = k;
        if ((loop[k] - sd.b).norm() < (loop[ib] - sd.b).norm()) ib = k;
      }
      const Vec3 tl = c.evaluate(loop[ia]).tangent;
      const int up = (loop[(ia + 1) % m] - loop[ia]).dot(tl) > 0 ? -1 : 1;  // index step against the circulation
      double seg = 0.0;
      for (std::size_t k = 0; k < m; ++k) seg += (loop[(k + 1) % m] - loop[k]).norm();
      seg /= static_cast<double>(m);
      auto upstream = [&](std::size_t i, double arc) {
        const long steps = static_cast<long>(std::lround(arc / std::max(seg, 1e-12)));
        return loop[wrap(static_cast<long>(i) + up * steps)];
      };
      for (double base : {0.55, 0.7, 0.9, 1.2})
        for (double extra : {0.0, 0.15, -0.15, 0.4})
          accept(upstream(ia, base * d1 + std::max(0.0, extra)), upstream(ib, base * d1 + std::max(0.0, -extra)));
    }
    const std::size_t on_gamma = out.size() + (n - out.size()) * 3 / 8;
    while (out.size() < on_gamma) {
      const std::size_t a = static_cast<std::size_t>(U(rng) * static_cast<double>(m)) % m;
      const auto b = at_distance(a, d0 + U(rng) * eps, U(rng) < 0.5 ? 1 : -1);
      const std::size_t before = out.size();
      if (b) accept(loop[a], *b);
      if (out.size() == before && U(rng) < 0.02) break;  // give up on a Gamma outside B
    }
  }
  std::vector<std::size_t> nodes;
  for (std::size_t k = 0; k < reg.footprint.size(); ++k)
    if (reg.footprint[k]) nodes.push_back(k);
  const Grid& G = reg.grid;
  for (std::size_t attempt = 0; out.size() < n && attempt < 100 * n && !nodes.empty(); ++attempt) {
    Vec2 xy;
    double a2;
    if (attempt % 2 == 0 && m > 0) {
      const Vec3& p = loop[static_cast<std::size_t>(U(rng) * static_cast<double>(m)) % m];
      xy = Vec2(p.x(), p.y()) + d0 * Vec2(U(rng) - 0.5, U(rng) - 0.5);
      const double lo = std::max(reg.D1, -0.5 * d1 * std::abs(c.sigma())), hi = std::min(reg.D2, 0.5 * d1 * std::abs(c.sigma()));
      a2 = lo + U(rng) * (hi - lo);
    } else {
      const std::size_t k = nodes[static_cast<std::size_t>(U(rng) * static_cast<double>(nodes.size())) % nodes.size()];
      xy = G.node(static_cast<int>(k % (G.nx + 1)), static_cast<int>(k / (G.nx + 1))) + G.h * Vec2(U(rng) - 0.5, U(rng) - 0.5);
      a2 = reg.D1 + U(rng) * (reg.D2 - reg.D1);
    }
    const Vec3 q1(xy.x(), xy.y(), (a2 + c.phi().eval_grad(xy.x(), xy.y()).value) / c.sigma());
    const double uz = attempt % 4 == 0 ? 0.0 : 2.0 * U(rng) - 1.0, az = 2.0 * M_PI * U(rng);
    const double sxy = std::sqrt(std::max(0.0, 1.0 - uz * uz));
    accept(q1, q1 + (d0 + U(rng) * eps) * Vec3(sxy * std::cos(az), sxy * std::sin(az), uz));
  }
  return out;
}

// Small groups: three robots in a row on Gamma, consecutive ones
// 2r~ .. 2r~ + eps apart (a crowded stretch of a converged team).
std::vector<std::vector<Vec3>> sample_triples(const io::Scenario& sc, const Region& reg, const std::vector<Vec3>& loop,
                                              std::size_t n, std::uint64_t seed) {
  const double d0 = 2.0 * sc.team.augmented_radius, eps = sc.team.epsilon;
  std::vector<std::vector<Vec3>> out;
  const std::size_t m = loop.size();
  if (m < 16) return out;
  std::mt19937_64 rng(seed ^ 0x7219ULL);
  std::uniform_real_distribution<double> U(0.0, 1.0);
  for (std::size_t attempt = 0; out.size() < n && attempt < 20 * n; ++attempt) {
    std::size_t i = static_cast<std::size_t>(U(rng) * static_cast<double>(m)) % m;
    std::vector<Vec3> g{loop[i]};
    for (int r = 1; r < 3; ++r) {
      const double d = d0 + U(rng) * eps;
      std::size_t k = 1;
      while (k < m && (loop[(i + k) % m] - g.back()).norm() < d) ++k;
      if (k >= m) break;
      i = (i + k) % m;
      g.push_back(loop[i]);
    }
    bool ok = g.size() == 3 && (g[0] - g[2]).norm() > d0;
    for (const auto& q : g) ok = ok && reg.in_B(sc.curve, q);
    if (ok) out.push_back(g);
  }
  return out;
}

}  // namespace

CheckReport check_scenario(const io::Scenario& sc, const CheckOptions& opt) {
  const auto t0 = std::chrono::steady_clock::now();
  CheckReport rep;
  rep.scenario = sc.source;
  rep.robots = sc.robots.size();
  const curve::Curve& c = sc.curve;
  const double rt = sc.team.augmented_radius, eps = sc.team.epsilon;
  const double d1 = 2.0 * rt + eps;
  auto add = [&](std::string g, std::string n, Status s, std::string m, std::vector<Vec3> w = {}) {
    rep.findings.push_back({std::move(g), std::move(n), s, std::move(m), std::move(w), std::nullopt});
  };

  rep.region = find_region(sc, opt.grid_cells);
  const Region& R = rep.region;
  const LevelSet& ls = R.gamma;
  const double W = std::max(R.box.width(), R.box.height());
  const std::string box_s = "search box x in [" + fmt(R.box.x0) + ", " + fmt(R.box.x1) + "], y in [" + fmt(R.box.y0) +
                            ", " + fmt(R.box.y1) + "]";

  // ---- the curve's form (Sec. 2, eqs. 2-3)
  add("curve", "alpha1_planar", Status::pass, "alpha1 depends on x and y only (the expression grammar has no z)");
  add("curve", "sigma", Status::pass, "sigma = " + fmt(c.sigma()) + " != 0: alpha2 = sigma z - Phi(x, y) (eq. 2)");
  std::size_t closed = 0, open = 0;
  for (const auto& k : ls.components) (k.closed ? closed : open) += 1;
  if (R.grid.non_finite > 0) {
    // where?
    Vec2 where(0, 0);
    bool in_fp = false;
    for (int j = 0; j <= R.grid.ny; ++j)
      for (int i = 0; i <= R.grid.nx; ++i)
        if (!std::isfinite(R.grid.at(i, j))) {
          const Vec2 p = R.grid.node(i, j);
          if (!in_fp) where = p;
          const double d = 0.0;
          (void)d;
        }
    add("curve", "defined", Status::warn,
        "alpha1 is not finite at " + std::to_string(R.grid.non_finite) + " grid node(s) of the " + box_s + ", e.g. at " + pt(where));
  }
  if (ls.components.empty()) {
    add("curve", "components", Status::fail, "alpha1 = 0 has no point in the " + box_s + ": there is no curve");
  } else if (closed == 1 && open == 0) {
    add("curve", "components", Status::pass,
        "alpha1 = 0 is one closed curve in the " + box_s + " (xy length " + fmt(ls.components[0].length) + " m)");
  } else {
    std::string m = "alpha1 = 0 has " + std::to_string(ls.components.size()) + " component(s) in the " + box_s + " (" +
                    std::to_string(closed) + " closed, " + std::to_string(open) + " open branch(es) reaching the box boundary); Gamma must be one simple closed curve:";
    std::vector<Vec3> w;
    for (std::size_t k = 0; k < ls.components.size() && k < 6; ++k) {
      const auto& comp = ls.components[k];
      Vec2 lo = comp.points[0], hi = comp.points[0];
      for (const auto& p : comp.points) { lo = lo.cwiseMin(p); hi = hi.cwiseMax(p); }
      m += " [" + std::to_string(k + 1) + "] " + (comp.closed ? "closed" : "open") + ", through " + pt(comp.points[0]) +
           ", x in [" + fmt(lo.x()) + ", " + fmt(hi.x()) + "], y in [" + fmt(lo.y()) + ", " + fmt(hi.y()) + "]";
      if (!comp.closed) m += " (leaves the box near " + pt(comp.points.back()) + ")";
      w.push_back(lift(c, comp.points[0]));
    }
    add("curve", "components", Status::fail, m, w);
  }
  if (!ls.components.empty()) {
    const double L = lifted_length(c, ls.components[0]);
    rep.gamma_length = std::isfinite(L) ? L : 0.0;
  }

  // ---- Assumption 2 (critical points) first: other checks use it.
  rep.critical_points = find_critical_points(c.alpha1(), R);
  auto cp_s = [&](const CriticalPoint& cp) {
    if (cp.points <= 1) return pt(cp.p);
    return "a set of " + std::to_string(cp.points) + " degenerate critical points (a ring or curve of them) through " + pt(cp.p) +
           ", x in [" + fmt(cp.lo.x()) + ", " + fmt(cp.hi.x()) + "], y in [" + fmt(cp.lo.y()) + ", " + fmt(cp.hi.y()) + "],";
  };
  const bool constant = rep.critical_points.size() == 1 && rep.critical_points[0].kind == "constant";
  std::vector<const CriticalPoint*> on_gamma, attracting_in, attracting_out, flat_in;
  for (const auto& cp : rep.critical_points) {
    if (cp.effect == "on Gamma") on_gamma.push_back(&cp);
    else if (cp.effect == "attracting") (cp.in_B ? attracting_in : attracting_out).push_back(&cp);
    else if (cp.effect == "flat" && cp.in_B) flat_in.push_back(&cp);
  }
  if (!on_gamma.empty()) {
    std::string m = "grad alpha1 = 0 on Gamma (the curve touches or crosses itself there; Assumption 2 and Lemma 3 fail) at";
    std::vector<Vec3> w;
    for (const auto* p : on_gamma) { m += " " + (p->points > 1 ? cp_s(*p) : pt(lift(c, p->p))); w.push_back(lift(c, p->p)); }
    add("curve", "simple", Status::fail, m, w);
  } else if (!ls.components.empty() && ls.median_grad > 0 && ls.min_grad < 1e-3 * ls.median_grad) {
    add("curve", "simple", Status::warn,
        "near-singular point on Gamma: |grad alpha1| = " + fmt(ls.min_grad) + " at " + pt(ls.min_grad_point) +
            " (median on Gamma " + fmt(ls.median_grad) + ")",
        {lift(c, ls.min_grad_point)});
  } else if (!ls.components.empty()) {
    add("curve", "simple", Status::pass,
        "no self-touching: min |grad alpha1| on Gamma = " + fmt(ls.min_grad) + " at " + pt(ls.min_grad_point) +
            " (median " + fmt(ls.median_grad) + ")");
  }

  // Gamma lifted to 3D (z = Phi / sigma), the main component.
  std::vector<Vec3> loop;
  bool lift_finite = true;
  if (!ls.components.empty())
    for (const auto& p : ls.components[0].points) {
      loop.push_back(lift(c, p));
      lift_finite = lift_finite && loop.back().allFinite();
    }
  if (!lift_finite) {
    add("curve", "lifted", Status::fail,
        "z = Phi / sigma is not finite on Gamma (sigma = " + fmt(c.sigma()) + "): Gamma has no point in 3D (its length, the capacity and the speed on it are undefined)");
    loop.clear();
    rep.gamma_length = 0.0;
  }
  const double rsum = worst_radius_sum(sc);
  // ---- Gamma's self-distance: two branches closer than r_i + r_j collide
  // when two robots pass them together (the integral curve of one, Gamma
  // itself, passes within r_i + r_j of the other: Assumption 3 (i) fails
  // on Gamma); closer than 2r~ + eps they block each other (capacity).
  if (loop.size() > 8) {
    // Branches: pairs farther apart along Gamma than pi/2 (2r~ + eps). Two
    // robots closer than that along the arc are within 2r~ + eps of each
    // other in 3D anyway on a gently curved Gamma (and a tight turn is the
    // capacity's business, the chord packing), so a pair of points of
    // Gamma that close is not two branches.
    rep.self_distance = gamma_self_distance(loop, 0.5 * M_PI * d1);
    const SelfDistance& sd = rep.self_distance;
    if (!sd.found) {
      add("curve", "self_distance", Status::pass, "Gamma has no two branches facing each other (no double normal between points more than pi/2 (2r~ + eps) = " + fmt(0.5 * M_PI * d1) + " m apart along it)");
    } else {
      CounterExample ce;
      ce.positions = {sd.a, sd.b};
      ce.distance = sd.distance;
      const std::string where = "Gamma passes " + fmt(sd.distance) + " m from itself between " + pt(sd.a) + " and " + pt(sd.b) +
                                " (" + fmt(sd.arc) + " m apart along it)";
      if (sd.distance <= rsum) {
        ce.limit = rsum;
        add("curve", "self_distance", Status::fail,
            where + ": not more than r_i + r_j = " + fmt(rsum) + " m: two robots passing there together collide (a waist the team cannot pass; Assumption 3 (i) fails on Gamma)",
            {sd.a, sd.b});
        rep.findings.back().counter_example = ce;
      } else if (sd.distance < d1) {
        ce.limit = d1;
        add("curve", "self_distance", Status::warn,
            where + ": less than 2r~ + eps = " + fmt(d1) + " m: robots on the two branches block each other there (fewer robots fit, see capacity)",
            {sd.a, sd.b});
        rep.findings.back().counter_example = ce;
      } else {
        add("curve", "self_distance", Status::pass, where + ": more than 2r~ + eps = " + fmt(d1) + " m");
      }
    }
  }

  // ---- Assumption 1
  {
    const std::size_t n = sc.robots.size();
    double closest = std::numeric_limits<double>::infinity();
    std::size_t ci = 0, cj = 0, close_pairs = 0;
    std::vector<std::size_t> order(n);
    for (std::size_t i = 0; i < n; ++i) order[i] = i;
    std::sort(order.begin(), order.end(), [&](auto a, auto b) { return sc.robots[a].position.x() < sc.robots[b].position.x(); });
    for (std::size_t a = 0; a < n; ++a) {
      for (std::size_t b = a + 1; b < n; ++b) {
        const auto& p = sc.robots[order[a]].position;
        const auto& q = sc.robots[order[b]].position;
        if (q.x() - p.x() > std::max(d1, closest)) break;
        const double d = (p - q).norm();
        if (d <= d1) ++close_pairs;
        if (d < closest) { closest = d; ci = order[a]; cj = order[b]; }
      }
    }
    if (n < 2) {
      add("assumption1", "separation", Status::pass, "one robot: no pair to separate");
    } else if (closest > d1) {
      add("assumption1", "separation", Status::pass,
          "initial separations > 2r~ + eps = " + fmt(d1) + " m (closest: " + fmt(closest) + " m, robots " +
              std::to_string(sc.robots[ci].id) + " and " + std::to_string(sc.robots[cj].id) + ")");
    } else {
      add("assumption1", "separation", Status::fail,
          std::to_string(close_pairs) + " pair(s) start within 2r~ + eps = " + fmt(d1) + " m; closest: robots " +
              std::to_string(sc.robots[ci].id) + " at " + pt(sc.robots[ci].position) + " and " +
              std::to_string(sc.robots[cj].id) + " at " + pt(sc.robots[cj].position) + ", " + fmt(closest) + " m apart",
          {sc.robots[ci].position, sc.robots[cj].position});
    }
    const double gtol = 1e-6 * (ls.median_grad > 0 ? ls.median_grad : 1.0);
    std::vector<Vec3> flat;
    std::string fm;
    for (const auto& r : sc.robots) {
      const curve::CurveSample s = c.evaluate(r.position);
      if (!(s.grad_alpha1.norm() > gtol)) {
        flat.push_back(r.position);
        if (flat.size() <= 5) fm += " robot " + std::to_string(r.id) + " at " + pt(r.position) + ";";
      }
    }
    if (flat.empty()) add("assumption1", "gradient", Status::pass, "grad alpha1 != 0 at every start");
    else add("assumption1", "gradient", Status::fail, "grad alpha1 = 0 (a critical point of alpha1) at the start of" + fm, flat);
    std::string bm = "B = {" + fmt(R.C1) + " < alpha1 < " + fmt(R.C2) + ", " + fmt(R.D1) + " < alpha2 < " + fmt(R.D2) +
                     "} holds every start (each robot's alpha1^2 and alpha2^2 never increase under eq. 4)";
    if (R.footprint_bounded) {
      add("assumption1", "region", Status::pass, bm + "; its xy footprint is bounded (" + fmt(R.footprint_area) + " m^2)");
    } else {
      add("assumption1", "region", Status::fail,
          bm + ", but its xy footprint reaches the " + box_s + ": B is not bounded (alpha1 does not grow away from the curve?)");
    }
  }

  // ---- Assumption 2 verdict
  {
    std::size_t rep_n = 0, sad = 0;
    for (const auto& cp : rep.critical_points) {
      if (!cp.in_B) continue;
      rep_n += cp.effect == "repelling";
      sad += cp.effect == "saddle";
    }
    if (constant) {
      const CriticalPoint& k = rep.critical_points[0];
      add("assumption2", "critical_points", Status::fail,
          "alpha1 is constant on the region (alpha1 = " + fmt(k.alpha1) + " on the " + box_s +
              "): grad alpha1 = 0 everywhere, no curve to converge to and no direction to move in",
          {Vec3(k.p.x(), k.p.y(), 0.0)});
    } else if (!attracting_in.empty()) {
      std::string m = "critical point(s) of alpha1 in B that attract the flow -grad(alpha1^2) (robots can stop there off Gamma):";
      std::vector<Vec3> w;
      for (const auto* p : attracting_in) {
        m += " " + cp_s(*p) + " local " + p->kind + " of alpha1 with alpha1 = " + fmt(p->alpha1) + ";";
        w.push_back({p->p.x(), p->p.y(), 0.0});
      }
      add("assumption2", "critical_points", Status::fail, m, w);
    } else if (!on_gamma.empty()) {
      add("assumption2", "critical_points", Status::fail, "grad alpha1 = 0 on Gamma (see curve.simple)");
    } else {
      std::string m = std::to_string(rep.critical_points.size()) + " critical point(s) of alpha1 in the search box; in B: " +
                      std::to_string(rep_n) + " repelling, " + std::to_string(sad) + " saddle(s), none attracting";
      for (const auto& cp : rep.critical_points)
        if (cp.in_B) m += "; " + cp_s(cp) + " " + cp.kind + ", alpha1 = " + fmt(cp.alpha1) + ", " + cp.effect;
      for (const auto& cp : rep.critical_points)
        if (!cp.in_B && cp.effect != "attracting") m += "; outside B: " + cp_s(cp) + " " + cp.kind + ", alpha1 = " + fmt(cp.alpha1) + ", " + cp.effect;
      if (!attracting_out.empty()) {
        m += "; attracting but outside B (|alpha1| there exceeds what robots starting in B can reach):";
        for (const auto* p : attracting_out) m += " " + cp_s(*p) + " alpha1 = " + fmt(p->alpha1);
      }
      add("assumption2", "critical_points", Status::pass, m);
    }
    if (!flat_in.empty() && !constant) {
      std::string m = "degenerate critical point(s) in B whose effect could not be decided:";
      for (const auto* p : flat_in) m += " " + cp_s(*p);
      add("assumption2", "degenerate", Status::warn, m);
    }
  }

  // ---- Assumption 3
  rep.assumption3 = check_assumption3(sc, R, opt.pairs, opt.seed);
  {
    const auto& a3 = rep.assumption3;
    const std::string base = std::to_string(a3.holds) + " of " + std::to_string(a3.pairs) + " sampled pairs (" +
                             fmt(100.0 * a3.fraction(), 5) + "%) at distance 2r~ = " + fmt(2 * rt) +
                             " in B separate to 2r~ + eps without touching ((i)-(ii))" +
                             (a3.handovers ? "; in " + std::to_string(a3.handovers) +
                                                 " of them (iii) fails literally (e.g. robots stacked vertically) and the priority passes to the other robot, which then escapes (Def. 6, Lemma 2)"
                                           : std::string("; (iii) holds throughout")) +
                             (a3.ties ? "; " + std::to_string(a3.ties) + " pair(s) tied (Def. 6: |Lambda_12 - Lambda_21| within the tie band, the id decides) examined in both orders"
                                      : std::string());
    if (a3.pairs == 0) {
      add("assumption3", "pairs", Status::warn, "no pair at distance 2r~ could be sampled in B (B too thin?)");
    } else if (a3.holds == a3.pairs) {
      add("assumption3", "pairs", Status::pass, base);
    } else {
      std::string m = base + "; worst counter-examples (q1 has priority):";
      std::vector<Vec3> w;
      for (const auto& f : a3.worst) {
        m += " q1 = " + pt(f.q1) + ", q2 = " + pt(f.q2) + ": " + f.reason + " at " + pt(f.at) + ";";
        w.push_back(f.q1);
      }
      add("assumption3", "pairs", Status::fail, m, w);
    }
  }

  // ---- Assumption 3 with the real dynamics: sampled pairs simulated
  // (the scenario's saturation, v_max and dt), both id orders.
  if (opt.sim_pairs > 0 && sc.robots.size() >= 2) {
    const auto pairs = sample_sim_pairs(sc, R, loop, rep.self_distance, opt.sim_pairs, opt.seed);
    sim::SimulationConfig cfg = sc.simulation;
    cfg.duration = std::clamp(4.0 * d1 / sc.team.v_max, 10.0, 40.0);
    if (cfg.steps() > 4000) cfg.duration = 4000 * cfg.dt;
    PairSimulation& ps = rep.pair_simulation;
    ps.duration = cfg.duration;
    // The two largest bodies (the worst r_i + r_j) and the smallest sensing radius.
    std::vector<sim::RobotSpec> team = sc.robots;
    std::sort(team.begin(), team.end(), [](const auto& a, const auto& b) { return a.params.radius > b.params.radius; });
    double minR = std::numeric_limits<double>::infinity();
    for (const auto& r : sc.robots) minR = std::min(minR, r.params.sensing_radius);
    control::RobotParams pa = team[0].params, pb = team[1].params;
    pa.sensing_radius = pb.sensing_radius = minR;
    std::optional<RolloutOutcome> hit, stuck;
    // One simulated pair or group: the worst collision and the first stop are kept.
    auto record = [&](const RolloutOutcome& o) {
      if (o.collided || o.error) {
        ++ps.collisions;
        if (!hit || o.min_distance < hit->min_distance) hit = o;
      } else if (o.deadlock && !stuck) {
        stuck = o;
      }
      if (o.deadlock && !o.collided) ++ps.stuck;
    };
    for (const auto& [qa, qb] : pairs) {
      ++ps.pairs;
      for (int order = 0; order < 2; ++order) {
        ++ps.runs;
        const std::vector<sim::RobotSpec> two{{order, qa, pa}, {1 - order, qb, pb}};
        record(rollout(sc, two, cfg));
      }
    }
    // Small groups: triples in a row on Gamma, ids ascending and descending along the row.
    if (sc.robots.size() >= 3) {
      control::RobotParams pc = team[2].params;
      pc.sensing_radius = minR;
      for (const auto& g : sample_triples(sc, R, loop, std::max<std::size_t>(4, opt.sim_pairs / 8), opt.seed)) {
        ++ps.groups;
        for (int order = 0; order < 2; ++order) {
          ++ps.runs;
          const std::vector<sim::RobotSpec> three{{order ? 2 : 0, g[0], pa}, {1, g[1], pb}, {order ? 0 : 2, g[2], pc}};
          record(rollout(sc, three, cfg));
        }
      }
    }
    const std::string base = std::to_string(ps.pairs) + " sampled pairs (on Gamma 2r~ .. 2r~ + eps apart, across narrow branches, near Gamma, in B)" +
                             (ps.groups ? " and " + std::to_string(ps.groups) + " triples in a row on Gamma" : std::string()) +
                             " simulated in both id orders with the scenario's dynamics (" +
                             std::string(control::to_string(sc.team.saturation)) + ", v_max = " + fmt(sc.team.v_max) +
                             ", dt = " + fmt(sc.simulation.dt) + ", " + fmt(ps.duration) + " s each)";
    auto ce_of = [](const RolloutOutcome& o) {
      CounterExample ce;
      if (o.id_a >= 0) { ce.ids = {o.id_a, o.id_b}; ce.positions = {o.pa, o.pb}; }
      ce.time = o.time;
      if (o.min_distance >= 0) ce.distance = o.min_distance;
      if (o.limit > 0) ce.limit = o.limit;
      return ce;
    };
    if (hit) {
      const RolloutOutcome& o = *hit;
      const std::string what = o.error ? "the run stopped: " + o.error_message
                                       : ids_s(o.id_a, o.id_b) + " collide: " + fmt(o.min_distance) + " m apart (r_i + r_j = " + fmt(o.limit) +
                                             ") at t = " + fmt(o.time) + " s, at " + pt(o.pa) + " and " + pt(o.pb);
      add("assumption3", "pair_dynamics", Status::fail, base + ": " + std::to_string(ps.collisions) + " run(s) collide; worst: " + what, {o.pa, o.pb});
      rep.findings.back().counter_example = ce_of(o);
    } else if (stuck) {
      const RolloutOutcome& o = *stuck;
      add("assumption3", "pair_dynamics", Status::warn,
          base + ": no collision; " + std::to_string(ps.stuck) + " run(s) of a pair stop off Gamma (W = " + fmt(o.final_W) + " after " + fmt(o.duration) +
              " s; closest " + ids_s(o.id_a, o.id_b) + " " + fmt(o.min_distance) + " m apart at t = " + fmt(o.time) + " s at " + pt(o.pa) + " and " + pt(o.pb) + ")",
          {o.pa, o.pb});
      rep.findings.back().counter_example = ce_of(o);
    } else {
      add("assumption3", "pair_dynamics", Status::pass, base + ": no collision, no pair stopped");
    }
  }

  // ---- Theorem 1 from the scenario's own starts: the team itself and
  // perturbed copies (ids permuted) simulated for the scenario's duration.
  {
    RolloutSummary& rs = rep.rollouts;
    const auto r0 = std::chrono::steady_clock::now();
    const std::size_t N = sc.robots.size();
    sim::SimulationConfig cfg = sc.simulation;
    const double work = static_cast<double>(N) * static_cast<double>(cfg.steps());
    int copies = opt.rollout_copies;
    while (copies > 0 && work * (1 + copies) > 2e7) --copies;
    if (N < 2) {
      rs.skipped = true;
      rs.skipped_reason = "one robot: nothing to collide with";
    } else if (N > opt.rollout_max_robots || work > 4e7) {
      rs.skipped = true;
      rs.skipped_reason = "team of " + std::to_string(N) + " robots for " + std::to_string(cfg.steps()) +
                          " steps: too large to simulate within check's budget (limit " + std::to_string(opt.rollout_max_robots) +
                          " robots, 4e7 robot-steps); run `perimeter run` to see";
    }
    if (!rs.skipped) {
      const double amp = std::min(0.01, 0.1 * eps);
      std::optional<RolloutOutcome> bad;
      int bad_run = -1;
      double worst_d = std::numeric_limits<double>::infinity();
      RolloutOutcome closest;
      for (int run = 0; run <= copies; ++run) {
        const std::vector<sim::RobotSpec> team =
            run == 0 ? sc.robots : perturbed_team(sc.robots, amp, d1, opt.seed * 7919ULL + static_cast<std::uint64_t>(run));
        if (team.empty()) continue;
        ++rs.runs;
        const RolloutOutcome o = rollout(sc, team, cfg);
        if (o.min_distance >= 0 && o.min_distance < worst_d) { worst_d = o.min_distance; closest = o; }
        rs.collided += o.collided;
        rs.errors += o.error;
        rs.deadlocked += o.deadlock && !o.collided;
        rs.not_converged += !o.converged && !o.error;
        const bool failed = o.collided || o.error || !o.converged;
        // Worst first: a collision, then an error, then a deadlock, then slowness.
        auto sev = [](const RolloutOutcome& x) { return x.collided ? 3 : x.error ? 2 : x.deadlock ? 1 : 0; };
        if (failed && (!bad || sev(o) > sev(*bad))) { bad = o; bad_run = run; }
      }
      rs.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - r0).count();
      const std::string base = "the team itself and " + std::to_string(rs.runs - 1) + " copies with the starts moved by at most " + fmt(amp) +
                               " m and the ids permuted, simulated for " + fmt(cfg.duration) + " s (kinematic, " +
                               control::to_string(sc.team.saturation) + ", v_max = " + fmt(sc.team.v_max) +
                               ", dt = " + fmt(cfg.dt) + ")";
      if (bad) {
        const RolloutOutcome& o = *bad;
        const std::string run_s = bad_run == 0 ? "the team itself" : "perturbed copy " + std::to_string(bad_run);
        std::string what;
        if (o.collided)
          what = ids_s(o.id_a, o.id_b) + " collide at t = " + fmt(o.time) + " s: " + fmt(o.min_distance) + " m apart (r_i + r_j = " + fmt(o.limit) + ") at " + pt(o.pa) + " and " + pt(o.pb);
        else if (o.error)
          what = "the run stopped: " + o.error_message;
        else
          what = std::string(o.deadlock ? "deadlock: the robots stop" : "no convergence") + " with W = " + fmt(o.final_W) + " (max V_i = " + fmt(o.final_max_V) +
                 ") at t = " + fmt(o.duration) + " s" + (o.deadlock ? " (Lemma 2)" : "") +
                 (o.id_a >= 0 ? "; closest " + ids_s(o.id_a, o.id_b) + " " + fmt(o.min_distance) + " m apart at t = " + fmt(o.time) + " s" : "");
        add("theorem1", "team", Status::fail,
            base + ": " + std::to_string(rs.collided) + " run(s) collide, " + std::to_string(rs.deadlocked) + " deadlock, " +
                std::to_string(rs.not_converged) + " do not converge; " + run_s + ": " + what,
            {o.pa, o.pb});
        CounterExample ce;
        if (o.id_a >= 0) { ce.ids = {o.id_a, o.id_b}; ce.positions = {o.pa, o.pb}; }
        ce.time = o.collided ? o.time : o.duration;
        if (o.min_distance >= 0) ce.distance = o.min_distance;
        if (o.limit > 0) ce.limit = o.limit;
        rep.findings.back().counter_example = ce;
      } else {
        add("theorem1", "team", Status::pass,
            base + ": every run converged without collision (closest: " +
                (closest.id_a >= 0 ? ids_s(closest.id_a, closest.id_b) + " " : std::string()) + fmt(closest.min_distance) +
                " m apart at t = " + fmt(closest.time) + " s)");
      }
    } else {
      add("theorem1", "team", N < 2 ? Status::pass : Status::warn, "not simulated: " + rs.skipped_reason);
    }
  }

  // ---- parameters
  {
    std::vector<Vec3> low;
    std::string lm;
    double minR = std::numeric_limits<double>::infinity();
    for (const auto& r : sc.robots) {
      minR = std::min(minR, r.params.sensing_radius);
      if (!(r.params.sensing_radius > d1)) {
        low.push_back(r.position);
        if (low.size() <= 5) lm += " robot " + std::to_string(r.id) + " (R = " + fmt(r.params.sensing_radius) + ")";
      }
    }
    if (low.empty()) add("parameters", "sensing_radius", Status::pass, "R_i > 2r~ + eps = " + fmt(d1) + " for every robot (min R_i = " + fmt(minR) + "): the modulation is continuous (Sec. 3)");
    else add("parameters", "sensing_radius", Status::fail,
             std::to_string(low.size()) + " robot(s) with R_i <= 2r~ + eps = " + fmt(d1) + ":" + lm +
                 ": delta_ij is 0 for every detected neighbour and the modulation jumps at the sensing boundary (Sec. 3 needs R_i > 2r~ + eps)", low);
    const double mr = max_radius(sc);
    double worst = 0.0;
    for (const auto& r : sc.robots) worst = std::max(worst, r.params.radius + mr);
    if (rt > worst) add("parameters", "augmented_radius", Status::pass, "r~ = " + fmt(rt) + " > r_i + max r_j = " + fmt(worst) + " (Def. 2)");
    else add("parameters", "augmented_radius", Status::pass, "r~ = " + fmt(rt) + " = r_i + max r_j = " + fmt(worst) + " (the boundary of Def. 2, as in the paper's Sec. 5.3)");
    const double step = sc.team.v_max * sc.simulation.dt;
    if (step >= eps) add("parameters", "step", Status::fail, "v_max dt = " + fmt(step) + " m >= eps = " + fmt(eps) + " m: a robot can cross the emergency band [2r~, 2r~ + eps] of Def. 4 in one step");
    else if (2 * step >= eps) add("parameters", "step", Status::warn, "2 v_max dt = " + fmt(2 * step) + " m >= eps = " + fmt(eps) + " m: two robots closing head-on can cross the emergency band in one step");
    else add("parameters", "step", Status::pass, "v_max dt = " + fmt(step) + " m, 2 v_max dt = " + fmt(2 * step) + " m < eps = " + fmt(eps) + " m: no pair crosses the emergency band in one step");
    // The velocity limit (docs/saturation.md): normalize undoes eq. (5)'s slowdown.
    switch (sc.team.saturation) {
      case control::Saturation::normalize:
        add("parameters", "saturation", Status::warn,
            "saturation normalize (the paper's v_max u / |u|) keeps |v| = v_max for a robot that yields: the "
            "slowdown of eq. (5) is undone until rho = 0, yielding robots tail the one ahead and teams well under "
            "capacity often never converge (measured: 47% of 256 random teams converged, against 99% with "
            "saturation scaled, docs/saturation.md); scaled is the paper's normalisation for a free robot that "
            "keeps the slowdown");
        break;
      case control::Saturation::clip:
        add("parameters", "saturation", Status::pass,
            "saturation clip: u min(1, v_max / |u|) (where |u| >> v_max it undoes eq. (5)'s slowdown as normalize "
            "does; saturation scaled converges most reliably, docs/saturation.md)");
        break;
      case control::Saturation::scaled:
        add("parameters", "saturation", Status::pass,
            "saturation scaled: v_max u / max(|u|, |u_free|): a free robot at v_max, a yielding one slowed by eq. (5)");
        break;
    }
    // Lemma 3: grad alpha1, grad alpha2 linearly independent on Gamma <=> |t| > 0.
    double min_t = std::numeric_limits<double>::infinity(), med_t = 0.0;
    Vec3 where(0, 0, 0);
    std::vector<double> ts;
    for (const auto& comp : ls.components)
      for (const auto& p : comp.points) {
        const Vec3 q = lift(c, p);
        const double t = c.evaluate(q).tangent.norm();
        if (!std::isfinite(t)) continue;
        ts.push_back(t);
        if (t < min_t) { min_t = t; where = q; }
      }
    if (!ts.empty()) { std::nth_element(ts.begin(), ts.begin() + ts.size() / 2, ts.end()); med_t = ts[ts.size() / 2]; }
    if (ts.empty()) add("parameters", "lemma3", Status::fail, "no point of Gamma to check Lemma 3 on");
    else if (!on_gamma.empty() || !(min_t > 1e-9 * med_t)) add("parameters", "lemma3", Status::fail, "grad alpha1 and grad alpha2 are dependent on Gamma: |t| = " + fmt(min_t) + " at " + pt(where), {where});
    else add("parameters", "lemma3", Status::pass, "grad alpha1 and grad alpha2 independent on Gamma: min |t| = " + fmt(min_t) + " at " + pt(where) + " (median " + fmt(med_t) + ")");
    (void)W;
    // Circulation speed on Gamma: alone on Gamma a robot's u = rho t = t.
    if (!loop.empty()) {
      const double vmax = sc.team.v_max;
      std::vector<double> v;
      double vmin = std::numeric_limits<double>::infinity();
      Vec3 wmin(0, 0, 0);
      for (const auto& q : loop) {
        const double t = c.evaluate(q).tangent.norm();
        if (!std::isfinite(t)) continue;
        const double sp = control::limited_speed(t, t, vmax, sc.team.saturation);  // a free robot: |u| = |u_free| = |t|
        v.push_back(sp);
        if (sp < vmin) { vmin = sp; wmin = q; }
      }
      if (!v.empty()) {
        std::nth_element(v.begin(), v.begin() + v.size() / 2, v.end());
        rep.speed = {vmin, v[v.size() / 2], vmax, wmin};
        const std::string m = "alone on Gamma a robot moves at |u| = |t| limited to v_max = " + fmt(vmax) + " m/s (" +
                              control::to_string(sc.team.saturation) + "): min " + fmt(vmin) + " m/s at " + pt(wmin) + ", median " +
                              fmt(rep.speed.median) + " m/s";
        if (rep.speed.median < 0.5 * vmax)
          add("parameters", "circulation_speed", Status::warn,
              m + ": the team circulates far below v_max (|grad alpha1 x grad alpha2| is small on Gamma; scale alpha1 or alpha2 up to circulate faster)", {wmin});
        else add("parameters", "circulation_speed", Status::pass, m);
      }
    }
  }

  // ---- capacity estimate (Lemma 2's N_max): the chord packing
  if (!loop.empty()) {
    const double L = lifted_length(c, ls.components[0]);
    rep.gamma_length = std::isfinite(L) ? L : 0.0;
    const double arc = std::isfinite(L) ? std::floor(L / d1) : 0.0;
    rep.capacity_bound = arc >= 0 && arc < 1e9 ? static_cast<int>(arc) : 0;
    rep.capacity.arc_bound = rep.capacity_bound;
    // Beyond 2e5 robots the packing costs seconds; on such a long curve the
    // arc bound stands in (said in the message).
    const bool packed = rep.capacity.arc_bound <= 200000;
    rep.capacity.chord_bound = packed ? chord_packing(loop, d1) : rep.capacity.arc_bound;
    const int N = static_cast<int>(sc.robots.size());
    const int chord = std::min(rep.capacity.arc_bound, rep.capacity.chord_bound);
    // The spacing at the packing (a bisection of packings): skipped for
    // very long curves (then the bound is the packing itself).
    double spacing = 0.0;
    bool waist = false;
    // (the spacing bisection costs ~25 packings: for more than 5000 robots
    // the packing itself is the bound, the conservative side)
    rep.capacity.bound = chord <= 5000 ? convergence_bound(loop, d1, chord, &spacing, &waist) : chord;
    const int K = rep.capacity.bound;
    const std::string m = "Gamma is " + fmt(rep.gamma_length) + " m long; at pairwise distance 2r~ + eps = " + fmt(d1) +
                          " m at most " + std::to_string(rep.capacity.chord_bound) + " robots fit on it (" +
                          (packed ? "chord packing" : "the arc bound: more than 2e5 robots, not packed") + "; arc bound floor(L / (2r~ + eps)) = " +
                          std::to_string(rep.capacity.arc_bound) + ")" +
                          (spacing > 0 ? ", and " + std::to_string(chord) + " can be spread at most " + fmt(spacing) + " m apart (" +
                                             fmt(spacing / d1, 3) + " (2r~ + eps); " + (spacing < kSpacingMargin * d1 ? "less" : "not less") +
                                             " than the " + fmt(kSpacingMargin, 3) + " (2r~ + eps) a ring of yielding robots needs to circulate)"
                                       : std::string()) +
                          (waist ? "; a waist narrower than 2r~ + eps (curve.self_distance) costs one more" : "") +
                          ": the convergence bound is " + std::to_string(rep.capacity.bound);
    if (N >= K && N > 1)
      add("capacity", "team_size", Status::fail,
          "the team of " + std::to_string(N) + " is at or above the convergence bound: " + m +
              "; a team that fills the curve has no room to circulate: predicted deadlock (Lemma 2; Theorem 1's convergence fails). At most " +
              std::to_string(std::max(K - 1, 1)) + " robots are predicted to converge (see `perimeter capacity`)");
    else add("capacity", "team_size", Status::pass, "team of " + std::to_string(N) + " below the convergence bound: " + m);
  }
  rep.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return rep;
}

std::string report_text(const CheckReport& r) {
  std::ostringstream o;
  o << "perimeter check: " << r.scenario << " (" << r.robots << " robots)\n";
  std::string group;
  const char* titles[][2] = {{"curve", "Curve form (Sec. 2)"},       {"assumption1", "Assumption 1"},
                             {"assumption2", "Assumption 2"},        {"assumption3", "Assumption 3"},
                             {"theorem1", "Theorem 1 (the scenario simulated)"},
                             {"parameters", "Parameters"},           {"capacity", "Capacity"}};
  for (const auto& t : titles) {
    bool any = false;
    for (const auto& f : r.findings) {
      if (f.group != t[0]) continue;
      if (!any) o << "\n" << t[1] << "\n";
      any = true;
      o << "  [" << to_string(f.status) << "] " << f.name << ": " << f.message << "\n";
    }
  }
  std::size_t fails = 0;
  for (const auto& f : r.findings) fails += f.status == Status::fail;
  o << "\n";
  switch (r.verdict()) {
    case Verdict::holds: o << "result: every guarantee holds (verdict: holds, exit 0)\n"; break;
    case Verdict::caveats:
      o << "result: every guarantee holds, with " << r.warnings() << " caveat(s) marked [warn] (verdict: holds_with_caveats, exit 3)\n";
      break;
    case Verdict::fails: o << "result: " << fails << " check(s) FAIL (verdict: fails, exit 1)\n"; break;
  }
  o << "(" << fmt(r.seconds, 3) << " s)\n";
  return o.str();
}

std::string report_json(const CheckReport& r) {
  using nlohmann::json;
  auto v3 = [](const Vec3& p) { return json::array({p.x(), p.y(), p.z()}); };
  json j;
  j["scenario"] = r.scenario;
  j["robots"] = r.robots;
  j["ok"] = r.ok();
  j["warnings"] = r.warnings();
  json fs = json::array();
  for (const auto& f : r.findings) {
    json w = json::array();
    for (const auto& p : f.where) w.push_back(v3(p));
    fs.push_back({{"group", f.group}, {"name", f.name}, {"status", f.status == Status::pass ? "pass" : f.status == Status::warn ? "warn" : "fail"},
                  {"message", f.message}, {"where", w}});
  }
  j["findings"] = fs;
  // One entry per check, stable ids (docs/check.md).
  json checks = json::array();
  for (const auto& f : r.findings) {
    json w = json::array();
    for (const auto& p : f.where) w.push_back(v3(p));
    json e = {{"id", f.id()}, {"group", f.group}, {"name", f.name},
              {"status", f.status == Status::pass ? "pass" : f.status == Status::warn ? "caveat" : "fail"},
              {"message", f.message}, {"where", w}};
    if (f.counter_example) {
      const CounterExample& c = *f.counter_example;
      json ps = json::array();
      for (const auto& p : c.positions) ps.push_back(v3(p));
      json ce = {{"ids", c.ids}, {"positions", ps}};
      auto num = [](const std::optional<double>& v) { return v && std::isfinite(*v) ? json(*v) : json(nullptr); };
      ce["time"] = num(c.time);
      ce["distance"] = num(c.distance);
      ce["limit"] = num(c.limit);
      e["counter_example"] = ce;
    } else {
      e["counter_example"] = nullptr;
    }
    checks.push_back(e);
  }
  j["checks"] = checks;
  j["verdict"] = to_string(r.verdict());
  j["exit_code"] = exit_code(r.verdict());
  const Region& R = r.region;
  j["region"] = {{"box", {R.box.x0, R.box.y0, R.box.x1, R.box.y1}}, {"C1", R.C1}, {"C2", R.C2}, {"D1", R.D1}, {"D2", R.D2},
                 {"bounded", R.footprint_bounded}, {"footprint_area", R.footprint_area}};
  json comps = json::array();
  for (const auto& c : R.gamma.components) comps.push_back({{"closed", c.closed}, {"open", c.touches_box}, {"xy_length", c.length}, {"points", c.points.size()}});
  j["gamma"] = {{"components", comps}, {"length", r.gamma_length}, {"min_grad_alpha1", R.gamma.min_grad}};
  json cps = json::array();
  for (const auto& c : r.critical_points)
    cps.push_back({{"x", c.p.x()}, {"y", c.p.y()}, {"alpha1", c.alpha1}, {"eigenvalues", {c.eig_min, c.eig_max}}, {"kind", c.kind}, {"effect", c.effect}, {"in_B", c.in_B},
                   {"points", c.points}, {"extent", {c.lo.x(), c.lo.y(), c.hi.x(), c.hi.y()}}});
  j["critical_points"] = cps;
  json worst = json::array();
  for (const auto& w : r.assumption3.worst) worst.push_back({{"q1", v3(w.q1)}, {"q2", v3(w.q2)}, {"at", v3(w.at)}, {"reason", w.reason}});
  j["assumption3"] = {{"pairs", r.assumption3.pairs}, {"holds", r.assumption3.holds}, {"handovers", r.assumption3.handovers}, {"fraction", r.assumption3.fraction()}, {"worst", worst}};
  j["assumption3"]["ties"] = r.assumption3.ties;
  j["capacity_bound"] = r.capacity_bound;
  j["capacity"] = {{"arc_bound", r.capacity.arc_bound}, {"chord_bound", r.capacity.chord_bound}, {"bound", r.capacity.bound},
                   {"team", r.robots}};
  j["self_distance"] = r.self_distance.found
                           ? json{{"distance", r.self_distance.distance}, {"a", v3(r.self_distance.a)}, {"b", v3(r.self_distance.b)}, {"arc", r.self_distance.arc}}
                           : json(nullptr);
  j["circulation_speed"] = {{"min", r.speed.min}, {"median", r.speed.median}, {"v_max", r.speed.v_max}, {"where_min", v3(r.speed.where_min)}};
  j["pair_simulation"] = {{"pairs", r.pair_simulation.pairs}, {"groups", r.pair_simulation.groups}, {"runs", r.pair_simulation.runs}, {"collisions", r.pair_simulation.collisions},
                          {"stuck", r.pair_simulation.stuck}, {"duration", r.pair_simulation.duration}};
  j["rollouts"] = {{"skipped", r.rollouts.skipped}, {"reason", r.rollouts.skipped_reason}, {"runs", r.rollouts.runs},
                   {"collided", r.rollouts.collided}, {"deadlocked", r.rollouts.deadlocked}, {"not_converged", r.rollouts.not_converged},
                   {"errors", r.rollouts.errors}, {"seconds", r.rollouts.seconds}};
  j["seconds"] = r.seconds;
  return j.dump(2) + "\n";
}

}  // namespace perimeter::analysis
