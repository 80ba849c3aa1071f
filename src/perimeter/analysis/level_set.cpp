// SPDX-License-Identifier: MIT
#include "perimeter/analysis/level_set.hpp"

#include <algorithm>
#include <array>
#include <cmath>

namespace perimeter::analysis {

Grid sample_grid(const curve::PlanarFunction& f, const Box& box, int cells) {
  Grid g;
  const double side = std::max(box.width(), box.height());
  g.h = side / cells;
  g.nx = std::max(2, static_cast<int>(std::ceil(box.width() / g.h)));
  g.ny = std::max(2, static_cast<int>(std::ceil(box.height() / g.h)));
  g.box = {box.x0, box.y0, box.x0 + g.nx * g.h, box.y0 + g.ny * g.h};
  g.value.resize(static_cast<std::size_t>(g.nx + 1) * (g.ny + 1));
  for (int j = 0; j <= g.ny; ++j) {
    for (int i = 0; i <= g.nx; ++i) {
      const Vec2 p = g.node(i, j);
      const double v = f.eval_grad(p.x(), p.y()).value;
      if (!std::isfinite(v)) ++g.non_finite;
      g.value[static_cast<std::size_t>(j) * (g.nx + 1) + i] = v;
    }
  }
  return g;
}

Vec2 project_to_zero(const curve::PlanarFunction& f, const Vec2& p0, double max_step, bool* converged) {
  Vec2 p = p0;
  bool ok = false;
  for (int it = 0; it < 30; ++it) {
    const curve::PlanarGrad g = f.eval_grad(p.x(), p.y());
    const double gg = g.dx * g.dx + g.dy * g.dy;
    if (!std::isfinite(g.value) || !(gg > 0.0) || !std::isfinite(gg)) break;
    const Vec2 step = -g.value / gg * Vec2(g.dx, g.dy);
    p += step;
    if ((p - p0).norm() > max_step) break;
    if (step.norm() <= 1e-13 * (1.0 + p.norm())) {
      ok = true;
      break;
    }
  }
  if (ok) {
    const double v = f.eval_grad(p.x(), p.y()).value;
    ok = std::isfinite(v);
  }
  if (converged) *converged = ok;
  return ok ? p : p0;
}

namespace {

bool positive(double v) { return v > 0.0; }  // non-finite counts as "not positive"

}  // namespace

LevelSet trace_level_set(const curve::PlanarFunction& f, const Grid& g) {
  const int nx = g.nx, ny = g.ny;
  const std::size_t n_h = static_cast<std::size_t>(nx) * (ny + 1);  // horizontal edges
  const std::size_t n_v = static_cast<std::size_t>(nx + 1) * ny;    // vertical edges
  auto h_edge = [&](int i, int j) { return static_cast<std::size_t>(j) * nx + i; };
  auto v_edge = [&](int i, int j) { return n_h + static_cast<std::size_t>(j) * (nx + 1) + i; };
  const std::size_t n_edges = n_h + n_v;
  std::vector<std::array<std::int64_t, 2>> adj(n_edges, {-1, -1});
  std::vector<char> used(n_edges, 0);
  auto link = [&](std::size_t a, std::size_t b) {
    for (auto e : {a, b}) used[e] = 1;
    auto add = [&](std::size_t from, std::size_t to) {
      auto& s = adj[from];
      if (s[0] < 0) s[0] = static_cast<std::int64_t>(to);
      else if (s[1] < 0) s[1] = static_cast<std::int64_t>(to);
    };
    add(a, b);
    add(b, a);
  };
  auto finite = [](double v) { return std::isfinite(v); };
  for (int j = 0; j < ny; ++j) {
    for (int i = 0; i < nx; ++i) {
      const double v00 = g.at(i, j), v10 = g.at(i + 1, j), v11 = g.at(i + 1, j + 1), v01 = g.at(i, j + 1);
      if (!finite(v00) || !finite(v10) || !finite(v11) || !finite(v01)) continue;
      const int c = (positive(v00) ? 1 : 0) | (positive(v10) ? 2 : 0) | (positive(v11) ? 4 : 0) | (positive(v01) ? 8 : 0);
      if (c == 0 || c == 15) continue;
      const std::size_t B = h_edge(i, j), T = h_edge(i, j + 1), L = v_edge(i, j), R = v_edge(i + 1, j);
      switch (c) {
        case 1: case 14: link(L, B); break;
        case 2: case 13: link(B, R); break;
        case 3: case 12: link(L, R); break;
        case 4: case 11: link(R, T); break;
        case 6: case 9: link(B, T); break;
        case 7: case 8: link(L, T); break;
        case 5: case 10: {
          const Vec2 m = g.node(i, j) + Vec2(0.5 * g.h, 0.5 * g.h);
          const double vc = f.eval_grad(m.x(), m.y()).value;
          if (positive(vc) == positive(v00)) {  // v00 and v11 joined through the centre
            link(B, R);
            link(T, L);
          } else {
            link(L, B);
            link(R, T);
          }
          break;
        }
        default: break;
      }
    }
  }
  // Crossing point of an edge: linear interpolation, then Newton.
  auto crossing = [&](std::size_t e) -> Vec2 {
    Vec2 a, b;
    double va, vb;
    if (e < n_h) {
      const int i = static_cast<int>(e % nx), j = static_cast<int>(e / nx);
      a = g.node(i, j); b = g.node(i + 1, j); va = g.at(i, j); vb = g.at(i + 1, j);
    } else {
      const std::size_t k = e - n_h;
      const int i = static_cast<int>(k % (nx + 1)), j = static_cast<int>(k / (nx + 1));
      a = g.node(i, j); b = g.node(i, j + 1); va = g.at(i, j); vb = g.at(i, j + 1);
    }
    const double s = va / (va - vb);
    const Vec2 p = a + std::clamp(s, 0.0, 1.0) * (b - a);
    return project_to_zero(f, p, 2.0 * g.h);
  };
  auto on_boundary = [&](std::size_t e) {
    if (e < n_h) {
      const int j = static_cast<int>(e / nx);
      return j == 0 || j == ny;
    }
    const int i = static_cast<int>((e - n_h) % (nx + 1));
    return i == 0 || i == nx;
  };

  LevelSet ls;
  std::vector<char> seen(n_edges, 0);
  std::vector<double> grads;
  ls.min_grad = std::numeric_limits<double>::infinity();
  auto walk = [&](std::size_t start) {
    LevelComponent c;
    std::int64_t prev = -1;
    std::size_t cur = start;
    for (;;) {
      seen[cur] = 1;
      c.points.push_back(crossing(cur));
      if (on_boundary(cur)) c.touches_box = true;
      std::int64_t next = -1;
      for (auto nb : adj[cur]) {
        if (nb >= 0 && nb != prev && !seen[static_cast<std::size_t>(nb)]) { next = nb; break; }
      }
      if (next < 0) {
        // closed if the start links back to the end
        bool back = false;
        for (auto nb : adj[cur]) back = back || (nb == static_cast<std::int64_t>(start) && c.points.size() > 2);
        c.closed = back && !c.touches_box;
        break;
      }
      prev = static_cast<std::int64_t>(cur);
      cur = static_cast<std::size_t>(next);
    }
    return c;
  };
  for (std::size_t e = 0; e < n_edges; ++e) {
    if (!used[e] || seen[e]) continue;
    // start an open branch at its end (degree 1) so the walk covers it whole
    std::size_t s = e;
    if (adj[e][1] >= 0) {
      // walk to an end if there is one
      std::int64_t prev = -1;
      std::size_t cur = e;
      for (std::size_t steps = 0; steps < n_edges; ++steps) {
        std::int64_t next = adj[cur][0] == prev ? adj[cur][1] : adj[cur][0];
        if (next < 0) break;
        if (static_cast<std::size_t>(next) == e) break;  // a loop
        prev = static_cast<std::int64_t>(cur);
        cur = static_cast<std::size_t>(next);
      }
      s = cur;
      if (adj[s][1] >= 0) s = e;
    }
    LevelComponent c = walk(s);
    for (std::size_t k = 0; k < c.points.size(); ++k) {
      const Vec2& p = c.points[k];
      const curve::PlanarGrad gr = f.eval_grad(p.x(), p.y());
      const double gn = std::hypot(gr.dx, gr.dy);
      if (std::isfinite(gn)) {
        grads.push_back(gn);
        if (gn < ls.min_grad) { ls.min_grad = gn; ls.min_grad_point = p; }
      }
      if (k + 1 < c.points.size()) c.length += (c.points[k + 1] - p).norm();
    }
    if (c.closed && c.points.size() > 1) c.length += (c.points.front() - c.points.back()).norm();
    ls.components.push_back(std::move(c));
  }
  if (!grads.empty()) {
    std::nth_element(grads.begin(), grads.begin() + grads.size() / 2, grads.end());
    ls.median_grad = grads[grads.size() / 2];
  } else {
    ls.min_grad = 0.0;
  }
  // Longest first.
  std::stable_sort(ls.components.begin(), ls.components.end(),
                   [](const auto& a, const auto& b) { return a.length > b.length; });
  return ls;
}

}  // namespace perimeter::analysis
