// SPDX-License-Identifier: MIT
#pragma once
// Arc-length parametrisation of one closed loop of Gamma = {alpha1 = 0} ∩
// {alpha2 = 0} (eq. (3)): a robot's phase along the perimeter, s in [0, L),
// increasing along the circulation t = grad alpha1 x grad alpha2 (eq. (4),
// third term). Used for the surveillance metrics (metrics/surveillance) and
// for spacing robots along Gamma.
//
// The loop is a closed polyline p_0 .. p_{M-1} (segment k joins p_k and
// p_{k+1 mod M}); s is measured along the polyline from p_0. A point's phase
// is that of its closest point on the polyline. ArcLength::of_curve refines
// sample_gamma's trace until every chord is within a small sagitta of Gamma
// (each bisection point projected onto Gamma), so L and s are Gamma's to
// ~1e-9 relative on smooth curves.

#include <cmath>
#include <cstdint>
#include <limits>
#include <vector>

#include "perimeter/core/types.hpp"
#include "perimeter/curve/curve.hpp"
#include "perimeter/curve/curve_sampling.hpp"

namespace perimeter::curve {

/// Arc-length parametrisation of one closed loop of Gamma (a polyline from
/// sample_gamma, ordered along the circulation t = grad a1 x grad a2).
/// Immutable after construction; every query is const noexcept, thread-safe
/// and allocation-free.
class ArcLength {
 public:
  /// Throws perimeter::InputError unless the loop is closed, has >= 3
  /// points, every point is finite and the length is > 0.
  explicit ArcLength(const GammaLoop& loop);

  /// The longest closed loop of sample_gamma(curve, params), refined (see
  /// the file comment); throws InputError when there is none.
  static ArcLength of_curve(const Curve& curve, const GammaSamplingParams& params);

  /// The same, in the box locate_gamma(curve) finds (the search every tool
  /// uses for a scenario's curve: on_curve/cloud layouts, runs' metrics).
  static ArcLength of_curve(const Curve& curve);

  double length() const noexcept { return length_; }  ///< L [m]

  struct Projection {
    double s = 0;       ///< arc length of the closest point [m], in [0, L)
    double distance = 0;  ///< |q - point| [m]; +infinity when q is not finite
    Vec3 point{};       ///< the closest point of the polyline
    /// project_near only: the point is an end of the arc searched (the
    /// distance may keep decreasing beyond it: project() to be sure).
    bool at_window_edge = false;
    /// The segment the closest point is on (a hint for the next
    /// project_near of a point moving along Gamma).
    std::size_t segment = 0;
  };

  /// Closest point of the closed polyline, s in [0, L). Exact (over every
  /// segment) through a uniform xy grid of the segments: O(1) for points near
  /// Gamma, O(M) for points far outside Gamma's xy bounding box. Ties go to
  /// the lowest segment index. A non-finite q gives s = 0, distance = +inf.
  Projection project(const Vec3& q) const noexcept;

  /// Same, searching only segments within `window` m of arc length around
  /// s_hint: O(window / h + log M), allocation-free (for on-board use each
  /// control step). The segments searched cover [s_hint - window, s_hint +
  /// window]; window >= L / 2 searches every segment.
  Projection project_near(const Vec3& q, double s_hint, double window) const noexcept {
    return project_near(q, s_hint, window, points_.size());
  }
  /// The same, with a guess of s_hint's segment (the last Projection's
  /// `segment`): checked, so any guess gives the same result; a right one
  /// saves the binary search, and its common case (project_near_short) is
  /// inlined into the caller's loop.
  Projection project_near(const Vec3& q, double s_hint, double window, std::size_t segment_hint) const noexcept {
    Projection p;
    if (project_near_short(q, s_hint, window, segment_hint, p)) return p;
    return project_near_searched(q, s_hint, window, segment_hint);
  }

  /// project_near(q, s_hint, window, segment_hint)'s common case: when
  /// s_hint is in [0, L), segment_hint is its
  /// segment, the window reaches at most one segment beyond it on either
  /// side and the closest point is not at the window's edge, sets `out` to
  /// exactly project_near's result and returns true; otherwise returns
  /// false, and `out` is untouched (call project_near).
  bool project_near_short(const Vec3& q, double s_hint, double window, std::size_t segment_hint,
                          Projection& out) const noexcept {
    const std::size_t m = segs_.size();
    if (!(window < 0.5 * length_) || !(s_hint >= 0.0 && s_hint < length_) || segment_hint >= m) return false;
    const std::size_t k0 = segment_hint;
    const Segment& s0 = segs_[k0];
    if (!(s0.s0 <= s_hint && s_hint < s0.s1)) return false;  // segment_of(s_hint, hint)'s check
    if (!q.allFinite()) return false;
    window = window > 0.0 ? window : 0.0;  // project_near's max(window, 0)
    double best_d2 = std::numeric_limits<double>::infinity(), best_t = 0.0;
    std::size_t best_k = m;
    closest_on(k0, q, best_d2, best_k, best_t);
    // project_near's two loops, each cut after one segment.
    std::size_t first = k0, last = k0;
    double ahead_start = (s0.s1 - s0.s0) - (s_hint - s0.s0);
    if (ahead_start <= window) {
      last = k0 + 1 < m ? k0 + 1 : 0;
      closest_on(last, q, best_d2, best_k, best_t);
      ahead_start += segs_[last].s1 - segs_[last].s0;
      if (ahead_start <= window) return false;
    }
    double behind_end = s_hint - s0.s0;
    if (behind_end <= window) {
      first = k0 > 0 ? k0 - 1 : m - 1;
      closest_on(first, q, best_d2, best_k, best_t);
      behind_end += segs_[first].s1 - segs_[first].s0;
      if (behind_end <= window) return false;
    }
    if (best_k == m) return false;  // no finite distance
    if ((best_k == first && best_t == 0.0) || (best_k == last && best_t == 1.0)) return false;  // at the edge
    out = make_projection(best_k, best_t, best_d2);
    return true;
  }

  /// The polyline's point at arc length s (taken modulo L; a non-finite s
  /// gives p_0).
  Vec3 point_at(double s) const noexcept;

  /// Arc length travelled from `from` to `to` along the circulation, in
  /// [0, L): (to - from) mod L.
  double ahead(double from, double to) const noexcept {
    if (!std::isfinite(from) || !std::isfinite(to)) return 0.0;
    return wrap(to - from);
  }

  /// s taken modulo L, in [0, L) (a non-finite s gives 0).
  double wrap(double s) const noexcept {
    if (s >= 0.0 && s < length_) return s;  // fmod(s, L) = s exactly
    return wrap_slow(s);
  }

  const std::vector<Vec3>& points() const noexcept { return points_; }
  /// arc()[k] = arc length of points()[k] from points()[0] (arc()[0] = 0).
  const std::vector<double>& arc() const noexcept { return arc_; }
  std::size_t segments() const noexcept { return points_.size(); }
  /// L / M, the mean segment [m].
  double mean_segment() const noexcept { return length_ / static_cast<double>(points_.size()); }
  /// The longest segment [m] (h of the O(window / h) bound).
  double max_segment() const noexcept { return max_segment_; }

 private:
  void build();
  double wrap_slow(double s) const noexcept;
  /// project_near's search, segment by segment (every case).
  Projection project_near_searched(const Vec3& q, double s_hint, double window, std::size_t segment_hint) const noexcept;
  /// The closest point of segment k to q, kept when closer than the best so
  /// far (a tie goes to the lower index: the result does not depend on the
  /// order the segments are searched in).
  void closest_on(std::size_t k, const Vec3& q, double& best_d2, std::size_t& best_k, double& best_t) const noexcept {
    const Segment& sg = segs_[k];
    const double dd = sg.d.squaredNorm();
    double t = dd > 0.0 ? (q - sg.a).dot(sg.d) / dd : 0.0;
    t = t < 0.0 ? 0.0 : (t > 1.0 ? 1.0 : t);  // std::clamp(t, 0, 1)
    const double d2 = (sg.a + t * sg.d - q).squaredNorm();
    if (d2 < best_d2 || (d2 == best_d2 && k < best_k)) {
      best_d2 = d2;
      best_k = k;
      best_t = t;
    }
  }
  Projection make_projection(std::size_t k, double t, double d2) const noexcept {
    const Segment& sg = segs_[k];
    Projection p;
    p.s = sg.s0 + t * (sg.s1 - sg.s0);
    if (!(p.s < length_)) p.s = 0.0;  // the end of the last segment is p_0
    p.point = sg.a + t * sg.d;
    p.distance = std::sqrt(d2);
    p.segment = k;
    return p;
  }
  std::size_t segment_of(double s) const noexcept;  ///< k with arc[k] <= s < arc[k+1] (s in [0, L))
  /// segment_of(s), trying `hint` first.
  std::size_t segment_of(double s, std::size_t hint) const noexcept;

  std::vector<Vec3> points_;
  std::vector<double> arc_;
  /// Segment k as every query reads it, in one cache line: its start a =
  /// p_k, d = p_{k+1} - p_k, and its arc-length ends s0 = arc_[k], s1 =
  /// arc_[k + 1] (L for the last). The same values the queries would
  /// compute from points_ and arc_, so the same bits.
  struct alignas(64) Segment {
    Vec3 a;
    Vec3 d;
    double s0 = 0.0;
    double s1 = 0.0;
  };
  std::vector<Segment> segs_;
  double length_ = 0.0;
  double max_segment_ = 0.0;

  // Uniform xy grid over the segments' bounding boxes (CSR: the segments of
  // cell c are cell_items_[cell_start_[c] .. cell_start_[c + 1])).
  double gx0_ = 0.0, gy0_ = 0.0, cell_ = 1.0;
  std::int64_t nx_ = 0, ny_ = 0;
  std::vector<std::uint32_t> cell_start_;
  std::vector<std::uint32_t> cell_items_;
};

}  // namespace perimeter::curve
