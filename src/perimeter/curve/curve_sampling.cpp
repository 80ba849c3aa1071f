// SPDX-License-Identifier: MIT
#include "perimeter/curve/curve_sampling.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>

#include "perimeter/core/error.hpp"

namespace perimeter::curve {
namespace {

[[noreturn]] void fail_sampling(const std::string& what) { throw InputError("curve sampling: " + what); }

// A crossing of alpha1 = 0 on a grid edge; edges are keyed by their lower
// node and direction: key = 2 * node + (0 horizontal | 1 vertical).
constexpr std::int64_t kNone = -1;

struct Crossing {
  double x = 0.0;
  double y = 0.0;
  std::int64_t next[2] = {kNone, kNone};  // neighbouring crossings (<= 2)
};

void link(std::vector<Crossing>& c, const std::vector<std::int64_t>& index, std::int64_t a, std::int64_t b) {
  const std::int64_t ia = index[a];
  const std::int64_t ib = index[b];
  if (ia == kNone || ib == kNone || ia == ib) return;
  auto add = [](Crossing& from, std::int64_t to) {
    if (from.next[0] == kNone) from.next[0] = to;
    else if (from.next[1] == kNone && from.next[0] != to) from.next[1] = to;
  };
  add(c[ia], ib);
  add(c[ib], ia);
}

// Newton projection onto alpha1 = 0 along the exact gradient. False when it
// does not reach the tolerance.
bool project(const PlanarFunction& a1, double& x, double& y, const GammaSamplingParams& p) {
  for (int k = 0; k < p.newton_iterations; ++k) {
    const PlanarGrad g = a1.eval_grad(x, y);
    if (!std::isfinite(g.value)) return false;
    if (std::abs(g.value) <= p.tolerance) return true;
    const double gg = g.dx * g.dx + g.dy * g.dy;
    if (!(gg > 0.0) || !std::isfinite(gg)) return false;
    x -= g.value * g.dx / gg;
    y -= g.value * g.dy / gg;
  }
  const double v = a1.eval_grad(x, y).value;
  return std::isfinite(v) && std::abs(v) <= p.tolerance;
}

}  // namespace

void SamplingBox::validate() const {
  if (!std::isfinite(x_min) || !std::isfinite(x_max) || !std::isfinite(y_min) || !std::isfinite(y_max))
    fail_sampling("box bounds must be finite");
  if (!(x_min < x_max) || !(y_min < y_max)) fail_sampling("box needs x_min < x_max and y_min < y_max");
  // Finite bounds can still be an infinite width (-1e308 .. 1e308): the grid
  // spacing would be inf / cells and the cell count NaN (fuzz: UBSan's
  // float-cast-overflow in sample_gamma; tests/fuzz/regressions/scenario/).
  if (!std::isfinite(x_max - x_min) || !std::isfinite(y_max - y_min))
    fail_sampling("box is too wide: x_max - x_min and y_max - y_min must be finite (at most about 1.8e308 m)");
}

void GammaSamplingParams::validate() const {
  box.validate();
  if (cells < 4 || cells > 20000) fail_sampling("cells must be in [4, 20000], got " + std::to_string(cells));
  if (newton_iterations < 1) fail_sampling("newton_iterations must be >= 1");
  if (!std::isfinite(tolerance) || !(tolerance > 0.0)) fail_sampling("tolerance must be finite and > 0");
}

std::vector<GammaLoop> sample_gamma(const Curve& curve, const GammaSamplingParams& p) {
  p.validate();
  const SamplingBox& b = p.box;
  const double wx = b.x_max - b.x_min;
  const double wy = b.y_max - b.y_min;
  const double h = std::max(wx, wy) / p.cells;
  const int nx = std::max(1, static_cast<int>(std::ceil(wx / h)));  // cells along x
  const int ny = std::max(1, static_cast<int>(std::ceil(wy / h)));
  const double hx = wx / nx;
  const double hy = wy / ny;
  const std::int64_t row = nx + 1;
  const PlanarFunction& a1 = curve.alpha1();

  auto node_x = [&](int i) { return b.x_min + hx * i; };
  auto node_y = [&](int j) { return b.y_min + hy * j; };
  std::vector<double> f(static_cast<std::size_t>(row * (ny + 1)));
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const double v = a1.eval_grad(node_x(i), node_y(j)).value;
      f[static_cast<std::size_t>(j * row + i)] = std::isfinite(v) ? v : 0.0;
    }
  auto val = [&](int i, int j) { return f[static_cast<std::size_t>(j * row + i)]; };
  auto neg = [&](int i, int j) { return val(i, j) < 0.0; };

  // Crossings on edges whose end nodes differ in sign (< 0 vs >= 0), by
  // linear interpolation.
  std::vector<std::int64_t> index(static_cast<std::size_t>(2 * row * (ny + 1)), kNone);
  std::vector<Crossing> cross;
  auto add_crossing = [&](std::int64_t key, double x0, double y0, double x1, double y1, double f0, double f1) {
    const double t = f0 / (f0 - f1);
    Crossing c;
    c.x = x0 + t * (x1 - x0);
    c.y = y0 + t * (y1 - y0);
    index[static_cast<std::size_t>(key)] = static_cast<std::int64_t>(cross.size());
    cross.push_back(c);
  };
  for (int j = 0; j <= ny; ++j)
    for (int i = 0; i <= nx; ++i) {
      const std::int64_t node = j * row + i;
      if (i < nx && neg(i, j) != neg(i + 1, j))
        add_crossing(2 * node, node_x(i), node_y(j), node_x(i + 1), node_y(j), val(i, j), val(i + 1, j));
      if (j < ny && neg(i, j) != neg(i, j + 1))
        add_crossing(2 * node + 1, node_x(i), node_y(j), node_x(i), node_y(j + 1), val(i, j), val(i, j + 1));
    }

  // Segments per cell: corners c0 (i,j), c1 (i+1,j), c2 (i+1,j+1), c3 (i,j+1);
  // edges e0 bottom, e1 right, e2 top, e3 left.
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const std::int64_t n0 = j * row + i;
      const std::int64_t e[4] = {2 * n0, 2 * (n0 + 1) + 1, 2 * (n0 + row), 2 * n0 + 1};
      std::int64_t hit[4];
      int k = 0;
      for (std::int64_t key : e)
        if (index[static_cast<std::size_t>(key)] != kNone) hit[k++] = key;
      if (k == 2) {
        link(cross, index, hit[0], hit[1]);
      } else if (k == 4) {  // saddle: the centre value decides which corners join
        const double centre = 0.25 * (val(i, j) + val(i + 1, j) + val(i + 1, j + 1) + val(i, j + 1));
        if ((centre < 0.0) == neg(i, j)) {  // c0, c2 joined: cut off c1 and c3
          link(cross, index, e[0], e[1]);
          link(cross, index, e[2], e[3]);
        } else {  // c1, c3 joined: cut off c0 and c2
          link(cross, index, e[0], e[3]);
          link(cross, index, e[1], e[2]);
        }
      }
    }

  // Chains: open ones from their ends first, then the closed loops.
  std::vector<char> used(cross.size(), 0);
  std::vector<GammaLoop> loops;
  auto trace = [&](std::size_t start, bool closed) {
    GammaLoop loop;
    loop.closed = closed;
    std::int64_t prev = kNone;
    std::int64_t cur = static_cast<std::int64_t>(start);
    std::vector<std::int64_t> order;
    while (cur != kNone && !used[static_cast<std::size_t>(cur)]) {
      used[static_cast<std::size_t>(cur)] = 1;
      order.push_back(cur);
      const Crossing& c = cross[static_cast<std::size_t>(cur)];
      std::int64_t nxt = c.next[0] != prev ? c.next[0] : c.next[1];
      if (nxt != kNone && used[static_cast<std::size_t>(nxt)]) nxt = c.next[0] == nxt ? c.next[1] : c.next[0];
      prev = cur;
      cur = (nxt != kNone && !used[static_cast<std::size_t>(nxt)]) ? nxt : kNone;
    }
    const double dup = 1e-9 * h;
    for (std::int64_t id : order) {
      double x = cross[static_cast<std::size_t>(id)].x;
      double y = cross[static_cast<std::size_t>(id)].y;
      if (!project(a1, x, y, p)) continue;
      const double z = curve.phi().eval_grad(x, y).value / curve.sigma();  // eq. (2): alpha2 = 0
      if (!std::isfinite(z)) continue;
      const Vec3 q(x, y, z);
      if (!loop.points.empty() && (loop.points.back() - q).head<2>().norm() <= dup) continue;
      loop.points.push_back(q);
    }
    if (closed && loop.points.size() > 1 && (loop.points.back() - loop.points.front()).head<2>().norm() <= dup)
      loop.points.pop_back();
    if (loop.points.size() < 2) return;
    // Orientation: along t = grad alpha1 x grad alpha2 on the whole.
    double along = 0.0;
    for (std::size_t k = 0; k + 1 < loop.points.size(); ++k)
      along += (loop.points[k + 1] - loop.points[k]).dot(curve.evaluate(loop.points[k]).tangent);
    if (along < 0.0) std::reverse(loop.points.begin(), loop.points.end());
    loops.push_back(std::move(loop));
  };
  for (std::size_t s = 0; s < cross.size(); ++s) {
    const Crossing& c = cross[s];
    if (!used[s] && (c.next[0] == kNone || c.next[1] == kNone)) trace(s, false);
  }
  for (std::size_t s = 0; s < cross.size(); ++s)
    if (!used[s]) trace(s, true);

  std::stable_sort(loops.begin(), loops.end(),
                   [](const GammaLoop& l, const GammaLoop& r) { return l.points.size() > r.points.size(); });
  return loops;
}

HeightGrid sample_alpha2_surface(const Curve& curve, const SamplingBox& box, int nx, int ny) {
  box.validate();
  if (nx < 2 || nx > 4096 || ny < 2 || ny > 4096) fail_sampling("surface grid needs 2 <= nx, ny <= 4096");
  HeightGrid g;
  g.box = box;
  g.nx = nx;
  g.ny = ny;
  g.z.resize(static_cast<std::size_t>(nx) * static_cast<std::size_t>(ny));
  for (int j = 0; j < ny; ++j) {
    const double y = box.y_min + (box.y_max - box.y_min) * j / (ny - 1);
    for (int i = 0; i < nx; ++i) {
      const double x = box.x_min + (box.x_max - box.x_min) * i / (nx - 1);
      g.z[static_cast<std::size_t>(j) * nx + i] = curve.phi().eval_grad(x, y).value / curve.sigma();  // eq. (2)
    }
  }
  return g;
}

const GammaLoop* longest_closed_well_inside(const std::vector<GammaLoop>& loops, const SamplingBox& b) {
  const GammaLoop* best = nullptr;
  double best_len = -1.0;
  const double mx = 0.05 * (b.x_max - b.x_min), my = 0.05 * (b.y_max - b.y_min);
  for (const auto& l : loops) {
    if (!l.closed || l.points.size() < 3) continue;
    bool inside = true;
    for (const Vec3& p : l.points) {
      if (p.x() < b.x_min + mx || p.x() > b.x_max - mx || p.y() < b.y_min + my || p.y() > b.y_max - my) {
        inside = false;
        break;
      }
    }
    if (!inside) continue;
    double len = 0.0;
    for (std::size_t k = 0; k < l.points.size(); ++k) len += (l.points[(k + 1) % l.points.size()] - l.points[k]).norm();
    if (len > best_len) {
      best_len = len;
      best = &l;
    }
  }
  return best;
}

std::optional<GammaSamplingParams> locate_gamma(const Curve& curve, std::vector<GammaLoop>* loops_out, int cells) {
  GammaSamplingParams p;
  p.cells = cells;
  std::vector<GammaLoop> loops;
  for (int k = 0; k <= 31; ++k) {
    const double h = std::ldexp(1.0, k);
    p.box = SamplingBox{-h, h, -h, h};
    loops = sample_gamma(curve, p);
    if (longest_closed_well_inside(loops, p.box)) {
      if (loops_out) *loops_out = std::move(loops);
      return p;
    }
  }
  return std::nullopt;
}

bool move_onto_gamma(const Curve& curve, Vec3& q) {
  double x = q.x(), y = q.y();
  const PlanarFunction& a1 = curve.alpha1();
  bool ok = false;
  for (int k = 0; k < 60; ++k) {
    const PlanarGrad g = a1.eval_grad(x, y);
    if (!std::isfinite(g.value)) return false;
    if (g.value == 0.0) {
      ok = true;
      break;
    }
    const double gg = g.dx * g.dx + g.dy * g.dy;
    if (!(gg > 0.0) || !std::isfinite(gg)) return false;
    // Newton's distance to Gamma, |alpha1| / |grad alpha1|, against a
    // tolerance relative to the point's size: alpha1 has units of its own
    // (a scaled curve multiplies it), so an absolute bound on it would be
    // out of reach of rounding on a large curve.
    if (std::abs(g.value) <= 1e-12 * (1.0 + std::hypot(x, y)) * std::sqrt(gg)) {
      ok = true;
      break;
    }
    x -= g.value * g.dx / gg;
    y -= g.value * g.dy / gg;
  }
  if (!ok) return false;
  const double z = curve.phi().eval_grad(x, y).value / curve.sigma();  // eq. (2): alpha2 = 0
  if (!std::isfinite(z)) return false;
  q = Vec3(x, y, z);
  return true;
}

}  // namespace perimeter::curve
