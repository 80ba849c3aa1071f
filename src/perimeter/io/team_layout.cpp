// SPDX-License-Identifier: MIT
#include "perimeter/io/team_layout.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <sstream>
#include <string>

#include "perimeter/core/error.hpp"
#include "perimeter/core/format.hpp"
#include "perimeter/core/random.hpp"
#include "perimeter/core/spatial_hash.hpp"

namespace perimeter::io {

namespace {

std::string fmt(double v, int precision = 6) { return format::general(v, precision); }  // core/format.hpp

// The loop search and the projection onto Gamma are curve/'s
// (curve_sampling.hpp: longest_closed_well_inside, locate_gamma,
// move_onto_gamma), the one search every tool uses.
const curve::GammaLoop* longest_closed(const std::vector<curve::GammaLoop>& loops, const curve::SamplingBox& b) {
  return curve::longest_closed_well_inside(loops, b);
}

}  // namespace

curve::ArcLength trace_longest_loop(const curve::Curve& curve, const curve::SamplingBox* box) {
  curve::GammaSamplingParams p;
  p.cells = 256;
  const curve::GammaLoop* found = nullptr;
  std::vector<curve::GammaLoop> loops;
  if (box) {
    p.box = *box;
    try {
      p.box.validate();  // finite bounds, x_min < x_max, a finite width
    } catch (const InputError& e) {
      throw LayoutError("box", e.what());
    }
    loops = curve::sample_gamma(curve, p);
    found = longest_closed(loops, p.box);
    if (!found) {
      throw LayoutError("box", "no closed piece of Gamma lies inside the box [" + fmt(box->x_min) + ", " +
                                   fmt(box->x_max) + "] x [" + fmt(box->y_min) + ", " + fmt(box->y_max) + "]");
    }
  } else {
    const std::optional<curve::GammaSamplingParams> located = curve::locate_gamma(curve, &loops, p.cells);
    if (!located) {
      throw LayoutError("box", "no closed piece of Gamma found about the origin (squares up to 2^31 m): give box: "
                               "[x_min, x_max, y_min, y_max]");
    }
    p = *located;
    found = longest_closed(loops, p.box);
  }
  // Refine: every segment of the coarse trace cut in 16, each point
  // projected onto Gamma (so the arc length is that of Gamma, not of the
  // coarse chords, to ~1e-6 relative).
  const std::vector<Vec3>& coarse = found->points;
  std::vector<Vec3> fine;
  fine.reserve(16 * coarse.size());
  constexpr int kSub = 16;
  for (std::size_t k = 0; k < coarse.size(); ++k) {
    const Vec3& a = coarse[k];
    const Vec3& b = coarse[(k + 1) % coarse.size()];
    fine.push_back(a);
    for (int j = 1; j < kSub; ++j) {
      Vec3 q = a + (static_cast<double>(j) / kSub) * (b - a);
      if (project_onto_gamma(curve, q)) fine.push_back(q);
    }
  }
  curve::GammaLoop loop;
  loop.closed = true;
  loop.points = std::move(fine);
  try {
    return curve::ArcLength(loop);
  } catch (const InputError& e) {  // a degenerate trace (no length, a point not finite)
    throw LayoutError("box", std::string("Gamma's loop cannot be parametrized by arc length: ") + e.what());
  }
}


bool project_onto_gamma(const curve::Curve& curve, Vec3& q) { return curve::move_onto_gamma(curve, q); }

ClosestPair closest_pair(const std::vector<Vec3>& points, double cell) {
  ClosestPair best{std::numeric_limits<double>::infinity(), 0, 0};
  spatial::PointHash hash(points, cell);
  for (std::uint32_t k = 0; k < points.size(); ++k) {
    hash.around(points[k], [&](std::uint32_t j) {
      const double d = (points[k] - points[j]).norm();
      if (d < best.distance) best = ClosestPair{d, j, k};
    });
    hash.insert(k);
  }
  return best;
}

std::vector<Vec3> place_on_curve(const curve::Curve& curve, const curve::ArcLength& loop, const OnCurveLayout& o) {
  if (!(o.phase >= 0.0 && o.phase < 1.0)) throw LayoutError("phase", "expected a number in [0, 1)");
  if (!(o.jitter >= 0.0) || !std::isfinite(o.jitter)) throw LayoutError("jitter", "expected a number >= 0 [m]");
  const std::size_t n = o.count;
  const double spacing = loop.length() / static_cast<double>(n);
  std::vector<Vec3> pts(n);
  random::Stream rng(o.seed);
  for (std::size_t k = 0; k < n; ++k) {
    Vec3 q = loop.point_at((static_cast<double>(k) + o.phase) * spacing);
    if (!project_onto_gamma(curve, q)) {
      throw LayoutError("", "could not project a point of the traced curve onto Gamma near (" + fmt(q.x()) + ", " +
                                fmt(q.y()) + ") (grad alpha1 = 0 there?)");
    }
    if (o.jitter > 0.0) {
      q += o.jitter * rng.in_unit_ball();
    }
    pts[k] = q;
  }
  if (n >= 2 && o.min_separation > 0.0) {
    const ClosestPair c = closest_pair(pts, std::max(o.min_separation, spacing));
    if (c.distance <= o.min_separation) {
      const double need = static_cast<double>(n) * (o.min_separation + 2.0 * o.jitter);
      std::ostringstream os;
      os << "robots " << c.i << " and " << c.j << " of this generator would start " << fmt(c.distance)
         << " m apart, not more than the required " << fmt(o.min_separation) << " m (Assumption 1: 2 r~ + eps)."
         << " Gamma is " << fmt(loop.length()) << " m long: spacing " << fmt(spacing) << " m for " << n << " robots";
      if (need > loop.length()) {
        os << "; at most " << static_cast<std::size_t>(loop.length() / (o.min_separation + 2.0 * o.jitter))
           << " fit, or scale the curve by curve.scale >= " << fmt(need / loop.length()) << " (times the current scale)";
      } else {
        os << " (Gamma passes close to itself there)";
      }
      throw LayoutError("count", os.str());
    }
  }
  return pts;
}

std::vector<Vec3> place_cloud(const curve::ArcLength& loop, const CloudLayout& o) {
  if (!(o.radius > 0.0) || !std::isfinite(o.radius)) throw LayoutError("radius", "expected a number > 0 [m]");
  if (!(o.min_separation > 0.0) || !std::isfinite(o.min_separation)) {
    throw LayoutError("min_separation", "expected a number > 0 [m]");
  }
  const std::size_t n = o.count;
  std::vector<Vec3> pts;
  pts.reserve(n);
  spatial::PointHash hash(pts, o.min_separation);
  random::Stream rng(o.seed);
  // Random sequential placement jams well before the tube is full: stop
  // after a long run of rejections rather than after O(N) attempts.
  constexpr std::size_t kMaxRejectedInARow = 20000;
  std::size_t rejected = 0;
  while (pts.size() < n) {
    if (++rejected > kMaxRejectedInARow) {
      std::ostringstream os;
      os << "could not place " << n << " robots more than " << fmt(o.min_separation) << " m apart in a tube of radius "
         << fmt(o.radius) << " m about Gamma (" << fmt(loop.length()) << " m long; placed " << pts.size()
         << "): enlarge radius or curve.scale, or lower count";
      throw LayoutError("count", os.str());
    }
    const Vec3 base = loop.point_at(loop.length() * rng.uniform());
    const Vec3 q = base + o.radius * rng.in_unit_ball();
    if (hash.any_within(q, o.min_separation)) continue;
    rejected = 0;
    pts.push_back(q);
    hash.insert(static_cast<std::uint32_t>(pts.size() - 1));
  }
  return pts;
}

std::vector<Vec3> place_ring(const RingLayout& o) {
  const std::size_t n = o.count;
  std::vector<Vec3> pts;
  pts.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double a = o.phase + 2.0 * std::numbers::pi * static_cast<double>(k) / static_cast<double>(n);
    pts.emplace_back(o.center.x() + o.radius * std::cos(a), o.center.y() + o.radius * std::sin(a), o.center.z());
  }
  return pts;
}

std::vector<Vec3> place_grid(const GridLayout& o) {
  const std::size_t n = o.count;
  const std::size_t c =
      o.columns > 0 ? o.columns : static_cast<std::size_t>(std::ceil(std::sqrt(static_cast<double>(n))));
  const std::size_t rows = (n + c - 1) / c;
  std::vector<Vec3> pts;
  pts.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double x = (static_cast<double>(k % c) - 0.5 * static_cast<double>(c - 1)) * o.spacing;
    const double y = (static_cast<double>(k / c) - 0.5 * static_cast<double>(rows - 1)) * o.spacing;
    pts.emplace_back(o.center.x() + x, o.center.y() + y, o.center.z());
  }
  return pts;
}

std::vector<Vec3> place_random(const RandomLayout& o) {
  const std::size_t n = o.count;
  const double radius = o.radius, sep = o.min_separation, z0 = o.z_min, z1 = o.z_max;
  auto num12 = [](double v) { return fmt(v, 12); };  // as the scenario reader's messages
  // Up front, a packing bound: points at mutual distances >= d in a disc
  // of radius R number at most 2 A / (sqrt(3) d^2) + P / (2 d) + 1
  // (Groemer's inequality for a convex region of area A = pi R^2 and
  // perimeter P = 2 pi R); in a cylinder of height H > 0 the balls of
  // diameter d about them are disjoint and lie in the cylinder grown by
  // d / 2, so at most 6 (R + d/2)^2 (H + d) / d^3 (volume). A count above
  // the bound cannot be placed: refused now, not after 200 n attempts.
  {
    const double H = z1 - z0;
    const double bound = H > 0.0 ? 6.0 * (radius + 0.5 * sep) * (radius + 0.5 * sep) * (H + sep) / (sep * sep * sep)
                                 : 2.0 * std::numbers::pi * radius * radius / (std::sqrt(3.0) * sep * sep) +
                                       std::numbers::pi * radius / sep + 1.0;
    if (static_cast<double>(n) > bound) {
      throw LayoutError("count", std::to_string(n) + " robots at separation >= " + num12(sep) +
                                     " m cannot fit in a disc of radius " + num12(radius) + " m" +
                                     (H > 0.0 ? " and height " + num12(H) + " m" : std::string()) + ": at most " +
                                     num12(std::floor(bound)) +
                                     (H > 0.0 ? " (volume bound)" : " (Groemer's packing bound)") +
                                     "; enlarge radius or z_range, or lower count or min_separation");
    }
  }
  std::vector<Vec3> pts;
  pts.reserve(n);
  random::Stream rng(o.seed);  // the same numbers on every platform (core/random.hpp)
  // Rejection sampling with a hash of cells of side `sep` (linear in N).
  spatial::PointHash hash(pts, sep);
  const std::size_t max_attempts = 200 * n + 10000;
  std::size_t attempts = 0;
  while (pts.size() < n) {
    if (++attempts > max_attempts) {
      throw LayoutError("", "could not place " + std::to_string(n) + " robots at separation >= " + num12(sep) +
                                " m in a disc of radius " + num12(radius) + " m (placed " +
                                std::to_string(pts.size()) + "): enlarge radius or z_range, or lower count");
    }
    const double a = 2.0 * std::numbers::pi * rng.uniform();
    const double r = radius * std::sqrt(rng.uniform());
    const double z = z0 + (z1 - z0) * rng.uniform();
    const Vec3 p(o.center.x() + r * std::cos(a), o.center.y() + r * std::sin(a), z);
    if (hash.any_within(p, sep)) continue;
    pts.push_back(p);
    hash.insert(static_cast<std::uint32_t>(pts.size() - 1));
  }
  return pts;
}

}  // namespace perimeter::io
