// SPDX-License-Identifier: MIT
#include "perimeter/report/curve_trace.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <string>
#include <unordered_map>

#include "perimeter/core/error.hpp"

namespace perimeter::report {

namespace {

struct Grid {
  int nx = 0, ny = 0;
  double x0 = 0, y0 = 0, hx = 0, hy = 0;
  std::vector<double> f;  // alpha1 at node (i, j): f[j * (nx + 1) + i]
  double at(int i, int j) const { return f[static_cast<std::size_t>(j) * static_cast<std::size_t>(nx + 1) + i]; }
  // Edge ids: horizontal (i, j)-(i+1, j), then vertical (i, j)-(i, j+1).
  long h_edge(int i, int j) const { return static_cast<long>(j) * nx + i; }
  long v_edge(int i, int j) const {
    return static_cast<long>(nx) * (ny + 1) + static_cast<long>(j) * (nx + 1) + i;
  }
};

// Newton steps along the exact gradient onto alpha1 = 0:
// p <- p - alpha1(p) grad / |grad|^2. A step longer than `max_step` (the
// gradient nearly vanishes) stops the refinement.
void project(const curve::PlanarFunction& a1, double& x, double& y, int iterations, double max_step) {
  for (int k = 0; k < iterations; ++k) {
    const curve::PlanarGrad g = a1.eval_grad(x, y);
    const double n2 = g.dx * g.dx + g.dy * g.dy;
    if (!(n2 > 0.0) || !std::isfinite(g.value)) return;
    const double sx = g.value * g.dx / n2, sy = g.value * g.dy / n2;
    if (std::hypot(sx, sy) > max_step) return;
    x -= sx;
    y -= sy;
    if (g.value == 0.0) return;
  }
}

}  // namespace

namespace {

std::vector<CurvePolyline> trace_once(const curve::Curve& curve, const TraceBox& box, const TraceParams& params) {
  const double w = box.x1 - box.x0, h = box.y1 - box.y0;
  if (!(std::isfinite(w) && std::isfinite(h) && w > 0 && h > 0)) {
    throw InputError("curve tracing: the box must have x1 > x0 and y1 > y0 (finite)");
  }
  const int cells = std::max(4, params.cells);
  Grid g;
  if (w >= h) {
    g.nx = cells;
    g.ny = std::max(4, static_cast<int>(std::ceil(cells * h / w)));
  } else {
    g.ny = cells;
    g.nx = std::max(4, static_cast<int>(std::ceil(cells * w / h)));
  }
  g.x0 = box.x0;
  g.y0 = box.y0;
  g.hx = w / g.nx;
  g.hy = h / g.ny;
  const curve::PlanarFunction& a1 = curve.alpha1();
  g.f.resize(static_cast<std::size_t>(g.nx + 1) * static_cast<std::size_t>(g.ny + 1));
  for (int j = 0; j <= g.ny; ++j) {
    for (int i = 0; i <= g.nx; ++i) {
      const double v = a1.eval_grad(g.x0 + i * g.hx, g.y0 + j * g.hy).value;
      g.f[static_cast<std::size_t>(j) * static_cast<std::size_t>(g.nx + 1) + i] = std::isfinite(v) ? v : 0.0;
    }
  }
  auto pos = [](double v) { return v >= 0.0; };

  // Each crossed edge links to the (at most two) crossed edges it shares a
  // segment with, one per cell on either side.
  std::unordered_map<long, std::array<long, 2>> adj;
  auto link1 = [&](long a, long b) {
    auto [it, inserted] = adj.try_emplace(a, std::array<long, 2>{-1, -1});
    auto& s = it->second;
    (s[0] < 0 ? s[0] : s[1]) = b;
  };
  auto link = [&](long a, long b) {
    link1(a, b);
    link1(b, a);
  };
  for (int j = 0; j < g.ny; ++j) {
    for (int i = 0; i < g.nx; ++i) {
      const double c0 = g.at(i, j), c1 = g.at(i + 1, j), c2 = g.at(i + 1, j + 1), c3 = g.at(i, j + 1);
      const long e0 = g.h_edge(i, j), e1 = g.v_edge(i + 1, j), e2 = g.h_edge(i, j + 1), e3 = g.v_edge(i, j);
      std::array<long, 4> crossed{};
      int n = 0;
      if (pos(c0) != pos(c1)) crossed[n++] = e0;
      if (pos(c1) != pos(c2)) crossed[n++] = e1;
      if (pos(c2) != pos(c3)) crossed[n++] = e2;
      if (pos(c3) != pos(c0)) crossed[n++] = e3;
      if (n == 2) {
        link(crossed[0], crossed[1]);
      } else if (n == 4) {  // saddle: the centre value decides which corners connect
        const double centre = a1.eval_grad(g.x0 + (i + 0.5) * g.hx, g.y0 + (j + 0.5) * g.hy).value;
        if (pos(centre) == pos(c0)) {
          link(e0, e1);
          link(e2, e3);
        } else {
          link(e3, e0);
          link(e1, e2);
        }
      }
    }
  }

  const long n_h = static_cast<long>(g.nx) * (g.ny + 1);
  const double max_step = 2.0 * std::hypot(g.hx, g.hy);
  auto point_on = [&](long e) {
    int i0, j0, i1, j1;
    if (e < n_h) {
      j0 = j1 = static_cast<int>(e / g.nx);
      i0 = static_cast<int>(e % g.nx);
      i1 = i0 + 1;
    } else {
      const long k = e - n_h;
      j0 = static_cast<int>(k / (g.nx + 1));
      i0 = i1 = static_cast<int>(k % (g.nx + 1));
      j1 = j0 + 1;
    }
    const double f0 = g.at(i0, j0), f1 = g.at(i1, j1);
    const double s = f0 == f1 ? 0.5 : f0 / (f0 - f1);  // linear interpolation of the crossing
    double x = g.x0 + (i0 + s * (i1 - i0)) * g.hx;
    double y = g.y0 + (j0 + s * (j1 - j0)) * g.hy;
    project(a1, x, y, params.newton_iterations, max_step);
    const double z = curve.phi().eval_grad(x, y).value / curve.sigma();  // alpha2 = 0, eq. (2)
    return Vec3(x, y, z);
  };

  std::vector<long> keys;
  keys.reserve(adj.size());
  for (const auto& [e, s] : adj) keys.push_back(e);
  std::sort(keys.begin(), keys.end());
  std::unordered_map<long, bool> used;
  std::vector<CurvePolyline> out;
  auto walk = [&](long start, bool closed) {
    CurvePolyline p;
    p.closed = closed;
    long prev = -1, cur = start;
    while (cur >= 0 && !used[cur]) {
      used[cur] = true;
      p.points.push_back(point_on(cur));
      const auto& s = adj[cur];
      const long next = s[0] != prev && s[0] >= 0 && !used[s[0]] ? s[0] : (s[1] != prev && s[1] >= 0 ? s[1] : -1);
      prev = cur;
      cur = next;
    }
    if (p.points.size() >= 2) out.push_back(std::move(p));
  };
  // Open pieces first (they start on the box boundary: one neighbour), then loops.
  for (const long e : keys) {
    if (!used[e] && adj[e][1] < 0) walk(e, false);
  }
  for (const long e : keys) {
    if (!used[e]) walk(e, true);
  }
  return out;
}

}  // namespace

std::vector<CurvePolyline> trace_curve(const curve::Curve& curve, const TraceBox& box, const TraceParams& params) {
  std::vector<CurvePolyline> coarse = trace_once(curve, box, params);
  // A piece much smaller than the box (a large team spread far around a
  // small curve) is traced again on its own box, grown by two coarse cells,
  // so that it gets the full resolution.
  const int cells = std::max(4, params.cells);
  const double cell = std::max(box.x1 - box.x0, box.y1 - box.y0) / cells;
  std::vector<CurvePolyline> out;
  for (auto& piece : coarse) {
    double x0 = piece.points[0].x(), x1 = x0, y0 = piece.points[0].y(), y1 = y0;
    for (const Vec3& q : piece.points) {
      x0 = std::min(x0, q.x());
      x1 = std::max(x1, q.x());
      y0 = std::min(y0, q.y());
      y1 = std::max(y1, q.y());
    }
    const TraceBox sub{std::max(box.x0, x0 - 2 * cell), std::min(box.x1, x1 + 2 * cell),
                       std::max(box.y0, y0 - 2 * cell), std::min(box.y1, y1 + 2 * cell)};
    const bool small = (sub.x1 - sub.x0) < 0.25 * (box.x1 - box.x0) && (sub.y1 - sub.y0) < 0.25 * (box.y1 - box.y0);
    if (!small) {
      out.push_back(std::move(piece));
      continue;
    }
    for (auto& fine : trace_once(curve, sub, params)) out.push_back(std::move(fine));
  }
  return out;
}

void write_curve_csv(const std::filesystem::path& path, const std::vector<CurvePolyline>& pieces) {
  const std::filesystem::path tmp = path.string() + ".partial";
  std::FILE* f = std::fopen(tmp.c_str(), "wb");
  if (!f) throw InputError(path.string() + ": cannot write");
  std::fputs("component,x,y,z\n", f);
  for (std::size_t c = 0; c < pieces.size(); ++c) {
    const auto& pts = pieces[c].points;
    const std::size_t n = pts.size() + (pieces[c].closed ? 1 : 0);
    for (std::size_t k = 0; k < n; ++k) {
      const Vec3& q = pts[k % pts.size()];
      std::fprintf(f, "%zu,%.17g,%.17g,%.17g\n", c, q.x(), q.y(), q.z());
    }
  }
  const bool ok = std::fclose(f) == 0;
  std::error_code ec;
  if (ok) std::filesystem::rename(tmp, path, ec);
  if (!ok || ec) throw InputError(path.string() + ": cannot write");
}

}  // namespace perimeter::report
