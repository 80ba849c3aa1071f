// SPDX-License-Identifier: MIT
#include "perimeter/curve/arc_length.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "perimeter/core/error.hpp"
#include "perimeter/core/format.hpp"

namespace perimeter::curve {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr std::size_t kMaxPoints = std::size_t{1} << 22;

double loop_length(const std::vector<Vec3>& pts) {
  double len = 0.0;
  for (std::size_t k = 0; k < pts.size(); ++k) len += (pts[(k + 1) % pts.size()] - pts[k]).norm();
  return len;
}

// Bisects the chord a-b while its midpoint, projected onto Gamma, is more than
// `tol` away from it (the chord's sagitta): appends the interior points, in
// order, to `out` (not a or b).
void refine_chord(const Curve& curve, const Vec3& a, const Vec3& b, double tol, int depth, std::vector<Vec3>& out) {
  if (depth <= 0 || out.size() >= kMaxPoints) return;
  const Vec3 mid = 0.5 * (a + b);
  Vec3 m = mid;
  if (!move_onto_gamma(curve, m)) return;  // keep the chord where Newton cannot reach Gamma
  if (!((m - mid).norm() > tol)) return;
  refine_chord(curve, a, m, tol, depth - 1, out);
  out.push_back(m);
  refine_chord(curve, m, b, tol, depth - 1, out);
}

GammaLoop refined(const Curve& curve, const GammaLoop& coarse) {
  // Sagitta tolerance: 1e-7 of the loop (arc minus chord is then ~1e-7 of each
  // chord or less), at most 1 mm (so a long curve is still traced to within
  // a millimetre of Gamma).
  const double tol = std::min(1e-7 * loop_length(coarse.points), 1e-3);
  GammaLoop out;
  out.closed = true;
  out.points.reserve(4 * coarse.points.size());
  const std::size_t n = coarse.points.size();
  for (std::size_t k = 0; k < n; ++k) {
    out.points.push_back(coarse.points[k]);
    refine_chord(curve, coarse.points[k], coarse.points[(k + 1) % n], tol, 24, out.points);
  }
  return out;
}

[[noreturn]] void fail(const std::string& what) { throw InputError("arc length: " + what); }

std::string box_text(const SamplingBox& b) {
  return "[" + format::general(b.x_min, 6) + ", " + format::general(b.x_max, 6) + "] x [" + format::general(b.y_min, 6) +
         ", " + format::general(b.y_max, 6) + "]";
}

}  // namespace

ArcLength::ArcLength(const GammaLoop& loop) {
  if (!loop.closed) fail("the loop of Gamma is not closed (it leaves the sampling box)");
  if (loop.points.size() < 3) fail("a closed loop needs at least 3 points, got " + std::to_string(loop.points.size()));
  for (std::size_t k = 0; k < loop.points.size(); ++k) {
    if (!loop.points[k].allFinite()) fail("point " + std::to_string(k) + " of the loop is not finite");
  }
  if (loop.points.size() > std::numeric_limits<std::uint32_t>::max() / 8) fail("too many points");
  points_ = loop.points;
  build();
}

ArcLength ArcLength::of_curve(const Curve& curve, const GammaSamplingParams& params) {
  const std::vector<GammaLoop> loops = sample_gamma(curve, params);
  const GammaLoop* best = nullptr;
  double best_len = -1.0;
  for (const GammaLoop& l : loops) {
    if (!l.closed || l.points.size() < 3) continue;
    const double len = loop_length(l.points);
    if (len > best_len) {
      best_len = len;
      best = &l;
    }
  }
  if (!best) fail("no closed loop of Gamma lies in the box " + box_text(params.box));
  return ArcLength(refined(curve, *best));
}

ArcLength ArcLength::of_curve(const Curve& curve) {
  std::vector<GammaLoop> loops;
  const std::optional<GammaSamplingParams> p = locate_gamma(curve, &loops);
  if (!p) fail("no closed loop of Gamma found about the origin (squares up to 2^31 m)");
  return ArcLength(refined(curve, *longest_closed_well_inside(loops, p->box)));
}

void ArcLength::build() {
  const std::size_t m = points_.size();
  arc_.assign(m, 0.0);
  double a = 0.0;
  max_segment_ = 0.0;
  double x0 = kInf, x1 = -kInf, y0 = kInf, y1 = -kInf;
  for (std::size_t k = 0; k < m; ++k) {
    arc_[k] = a;
    const double len = (points_[(k + 1) % m] - points_[k]).norm();
    a += len;
    max_segment_ = std::max(max_segment_, len);
    x0 = std::min(x0, points_[k].x());
    x1 = std::max(x1, points_[k].x());
    y0 = std::min(y0, points_[k].y());
    y1 = std::max(y1, points_[k].y());
  }
  length_ = a;
  if (!(length_ > 0.0) || !std::isfinite(length_)) fail("the loop has no length");
  segs_.resize(m);
  for (std::size_t k = 0; k < m; ++k) {
    segs_[k].a = points_[k];
    segs_[k].d = points_[(k + 1) % m] - points_[k];
    segs_[k].s0 = arc_[k];
    segs_[k].s1 = k + 1 < m ? arc_[k + 1] : length_;
  }

  // The grid: cells of at least two mean segments, and at most ~4 M cells.
  const double wx = x1 - x0, wy = y1 - y0;
  double c = std::max(2.0 * length_ / static_cast<double>(m), std::sqrt(wx * wy / (4.0 * static_cast<double>(m))));
  c = std::max(c, 1e-9 * (1.0 + std::max(std::abs(x0), std::abs(y0)) + std::max(wx, wy)));
  cell_ = c;
  gx0_ = x0;
  gy0_ = y0;
  nx_ = static_cast<std::int64_t>(std::floor(wx / c)) + 1;
  ny_ = static_cast<std::int64_t>(std::floor(wy / c)) + 1;
  const std::size_t cells = static_cast<std::size_t>(nx_ * ny_);
  auto cell_range = [&](std::size_t k, std::int64_t& i0, std::int64_t& i1, std::int64_t& j0, std::int64_t& j1) {
    const Vec3& p = points_[k];
    const Vec3& q = points_[(k + 1) % m];
    auto ix = [&](double x) { return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((x - gx0_) / c)), 0, nx_ - 1); };
    auto iy = [&](double y) { return std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((y - gy0_) / c)), 0, ny_ - 1); };
    i0 = ix(std::min(p.x(), q.x()));
    i1 = ix(std::max(p.x(), q.x()));
    j0 = iy(std::min(p.y(), q.y()));
    j1 = iy(std::max(p.y(), q.y()));
  };
  std::vector<std::uint32_t> count(cells + 1, 0);
  for (std::size_t k = 0; k < m; ++k) {
    std::int64_t i0, i1, j0, j1;
    cell_range(k, i0, i1, j0, j1);
    for (std::int64_t j = j0; j <= j1; ++j)
      for (std::int64_t i = i0; i <= i1; ++i) ++count[static_cast<std::size_t>(j * nx_ + i) + 1];
  }
  for (std::size_t k = 0; k < cells; ++k) count[k + 1] += count[k];
  cell_start_ = count;
  cell_items_.assign(count[cells], 0);
  for (std::size_t k = 0; k < m; ++k) {  // segments in increasing index within every cell
    std::int64_t i0, i1, j0, j1;
    cell_range(k, i0, i1, j0, j1);
    for (std::int64_t j = j0; j <= j1; ++j)
      for (std::int64_t i = i0; i <= i1; ++i) cell_items_[count[static_cast<std::size_t>(j * nx_ + i)]++] = static_cast<std::uint32_t>(k);
  }
}

ArcLength::Projection ArcLength::project(const Vec3& q) const noexcept {
  if (!q.allFinite()) return Projection{0.0, kInf, points_[0]};
  // The cell of q's xy clamped to the grid: for a point y of the grid's
  // rectangle, |q - y| >= |clamp(q) - y| (projection onto a convex set), and
  // every point of a cell k + 1 rings away from clamp(q)'s is >= k c from it
  // in xy, so >= k c from q in 3D: after ring k nothing unvisited is closer
  // than k c (a segment is listed in every cell its xy bounding box meets).
  const double cx = std::clamp(q.x(), gx0_, gx0_ + static_cast<double>(nx_) * cell_);
  const double cy = std::clamp(q.y(), gy0_, gy0_ + static_cast<double>(ny_) * cell_);
  const std::int64_t ix = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((cx - gx0_) / cell_)), 0, nx_ - 1);
  const std::int64_t iy = std::clamp<std::int64_t>(static_cast<std::int64_t>(std::floor((cy - gy0_) / cell_)), 0, ny_ - 1);
  double best_d2 = kInf, best_t = 0.0;
  std::size_t best_k = points_.size();
  auto visit = [&](std::int64_t i, std::int64_t j) {
    if (i < 0 || j < 0 || i >= nx_ || j >= ny_) return;
    const std::size_t c = static_cast<std::size_t>(j * nx_ + i);
    for (std::uint32_t n = cell_start_[c]; n < cell_start_[c + 1]; ++n) closest_on(cell_items_[n], q, best_d2, best_k, best_t);
  };
  const std::int64_t rings = std::max(nx_, ny_);
  for (std::int64_t k = 0; k <= rings; ++k) {
    if (k == 0) {
      visit(ix, iy);
    } else {
      for (std::int64_t i = ix - k; i <= ix + k; ++i) {
        visit(i, iy - k);
        visit(i, iy + k);
      }
      for (std::int64_t j = iy - k + 1; j <= iy + k - 1; ++j) {
        visit(ix - k, j);
        visit(ix + k, j);
      }
    }
    if (best_k < points_.size()) {
      const double bound = static_cast<double>(k) * cell_;
      if (best_d2 <= bound * bound) break;
    }
  }
  return make_projection(best_k, best_t, best_d2);
}

ArcLength::Projection ArcLength::project_near_searched(const Vec3& q, double s_hint, double window,
                                                      std::size_t segment_hint) const noexcept {
  if (!q.allFinite()) return Projection{0.0, kInf, points_[0]};
  const std::size_t m = points_.size();
  double best_d2 = kInf, best_t = 0.0;
  std::size_t best_k = m;
  if (!(window < 0.5 * length_) || !std::isfinite(s_hint)) {
    for (std::size_t k = 0; k < m; ++k) closest_on(k, q, best_d2, best_k, best_t);
    return make_projection(best_k, best_t, best_d2);
  }
  window = std::max(window, 0.0);
  const double s0 = wrap(s_hint);
  const std::size_t k0 = segment_of(s0, segment_hint);
  closest_on(k0, q, best_d2, best_k, best_t);
  std::size_t visited = 1;
  auto seg_len = [&](std::size_t k) { return segs_[k].s1 - segs_[k].s0; };
  // Forward: segments whose start is within `window` ahead of s0 (distances
  // accumulated segment by segment: no fmod in the loop).
  std::size_t first = k0, last = k0;
  double ahead_start = seg_len(k0) - (s0 - segs_[k0].s0);
  for (std::size_t k = (k0 + 1) % m; visited < m && ahead_start <= window; k = (k + 1) % m, ++visited) {
    closest_on(k, q, best_d2, best_k, best_t);
    ahead_start += seg_len(k);
    last = k;
  }
  // Backward: segments whose end is within `window` behind s0.
  double behind_end = s0 - segs_[k0].s0;
  for (std::size_t k = (k0 + m - 1) % m; visited < m && behind_end <= window; k = (k + m - 1) % m, ++visited) {
    closest_on(k, q, best_d2, best_k, best_t);
    behind_end += seg_len(k);
    first = k;
  }
  Projection p = make_projection(best_k, best_t, best_d2);
  p.at_window_edge = visited < m && ((best_k == first && best_t == 0.0) || (best_k == last && best_t == 1.0));
  return p;
}

std::size_t ArcLength::segment_of(double s) const noexcept {
  const auto it = std::upper_bound(arc_.begin(), arc_.end(), s);
  return it == arc_.begin() ? 0 : static_cast<std::size_t>(it - arc_.begin()) - 1;
}

std::size_t ArcLength::segment_of(double s, std::size_t hint) const noexcept {
  // arc_ is non-decreasing and arc_[0] = 0 <= s: the k with arc_[k] <= s <
  // arc_[k + 1] (or k = M - 1 with arc_[k] <= s) is unique, and it is
  // upper_bound's answer minus one.
  const std::size_t m = arc_.size();
  if (hint < m && arc_[hint] <= s && (hint + 1 == m || s < arc_[hint + 1])) return hint;
  return segment_of(s);
}

double ArcLength::wrap_slow(double s) const noexcept {
  if (!std::isfinite(s)) return 0.0;
  double r = std::fmod(s, length_);
  if (r < 0.0) r += length_;
  if (!(r < length_)) r = 0.0;
  return r;
}

Vec3 ArcLength::point_at(double s) const noexcept {
  if (!std::isfinite(s)) return points_[0];
  s = wrap(s);
  const std::size_t m = points_.size();
  const std::size_t k = segment_of(s);
  const double seg_end = k + 1 < m ? arc_[k + 1] : length_;
  const double len = seg_end - arc_[k];
  const double t = len > 0.0 ? std::clamp((s - arc_[k]) / len, 0.0, 1.0) : 0.0;
  return points_[k] + t * (points_[(k + 1) % m] - points_[k]);
}


}  // namespace perimeter::curve
