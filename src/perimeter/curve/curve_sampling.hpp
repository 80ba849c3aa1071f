// SPDX-License-Identifier: MIT
#pragma once

#include <optional>
#include <vector>

#include "perimeter/core/types.hpp"
#include "perimeter/curve/curve.hpp"

namespace perimeter::curve {

/// An axis-aligned rectangle of the xy plane [m] in which curves are sought.
struct SamplingBox {
  double x_min = -3.0;
  double x_max = 3.0;
  double y_min = -3.0;
  double y_max = 3.0;

  /// Throws perimeter::InputError unless every bound is finite and
  /// x_min < x_max, y_min < y_max.
  void validate() const;
};

/// How Gamma is traced.
struct GammaSamplingParams {
  SamplingBox box;
  int cells = 200;             ///< marching-squares cells along the longer side of the box
  int newton_iterations = 40;  ///< per point, onto alpha1 = 0
  double tolerance = 1e-12;    ///< |alpha1| at which Newton stops

  /// Throws perimeter::InputError for a bad box, cells < 4 or > 20000,
  /// newton_iterations < 1 or a tolerance that is not finite and positive.
  void validate() const;
};

/// One connected piece of Gamma, as an ordered polyline.
struct GammaLoop {
  /// Points on Gamma (|alpha1| <= tolerance, alpha2 = 0 up to rounding),
  /// ordered along the circulation direction t = grad alpha1 x grad alpha2
  /// (eq. (4), third term). A closed loop does not repeat its first point.
  std::vector<Vec3> points;
  bool closed = true;  ///< false: the piece leaves the box at both ends
};

/// Samples Gamma = {alpha1 = 0} ∩ {alpha2 = 0} (eq. (3)) inside the box:
/// marching squares on alpha1 over a grid (saddle cells resolved by the
/// centre value), each crossing projected onto alpha1 = 0 by Newton steps
/// along the exact gradient, q <- q - alpha1 grad / |grad|^2, then lifted to
/// z = Phi(x, y) / sigma so that alpha2 = sigma z - Phi = 0 (eq. (2)).
/// Every component of alpha1 = 0 in the box gives one GammaLoop; points
/// where Newton does not reach the tolerance (a singular gradient) are left
/// out. Loops are returned longest first.
std::vector<GammaLoop> sample_gamma(const Curve& curve, const GammaSamplingParams& params);

/// The longest closed loop whose points all keep 5% of the box's side from
/// every edge (so the trace is not clipped by the box); null when none is.
const GammaLoop* longest_closed_well_inside(const std::vector<GammaLoop>& loops, const SamplingBox& box);

/// Where a scenario's curve is sought when no box is given (the one search
/// of every tool: the on_curve / cloud layouts, the runs' arc length): squares
/// [-2^k, 2^k]^2 about the origin, k = 0 .. 31, each sampled with `cells`
/// cells, until one holds a closed loop well inside it
/// (longest_closed_well_inside). Returns those params (the box found) and,
/// through `loops`, that box's sample_gamma; nullopt when no square up to
/// 2^31 m holds one.
std::optional<GammaSamplingParams> locate_gamma(const Curve& curve, std::vector<GammaLoop>* loops = nullptr, int cells = 256);

/// Moves q onto Gamma: Newton steps on alpha1 along its exact gradient (to
/// |alpha1| / |grad alpha1| <= 1e-12 (1 + |(x, y)|), at most 60 steps), then
/// z = Phi(x, y) / sigma (eq. (2)). False (q unchanged) when Newton does not
/// converge (a singular gradient, a non-finite value).
bool move_onto_gamma(const Curve& curve, Vec3& q);

/// The surface alpha2 = 0, z = Phi(x, y) / sigma (eq. (2)), on a regular grid.
struct HeightGrid {
  SamplingBox box;
  int nx = 0;  ///< nodes along x (>= 2), x_i = x_min + i (x_max - x_min) / (nx - 1)
  int ny = 0;  ///< nodes along y (>= 2)
  std::vector<double> z;  ///< z[j * nx + i] at (x_i, y_j)
};

/// Samples alpha2 = 0 at nx x ny nodes. Throws perimeter::InputError for a
/// bad box or nx, ny outside [2, 4096].
HeightGrid sample_alpha2_surface(const Curve& curve, const SamplingBox& box, int nx, int ny);

}  // namespace perimeter::curve
