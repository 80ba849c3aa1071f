// SPDX-License-Identifier: MIT
#pragma once
// Points of Gamma = {alpha1 = 0} ∩ {alpha2 = 0} (eq. (3)) for drawing it.
// alpha1 depends on (x, y) only (Sec. 2), so Gamma is the zero set of alpha1
// in the plane, lifted by alpha2 = sigma z - Phi = 0 (eq. (2)): z = Phi / sigma.
// The planar zero set is found by marching squares on a grid, each crossing
// refined by Newton steps along the exact gradient of alpha1 onto alpha1 = 0.

#include <filesystem>
#include <vector>

#include "perimeter/core/types.hpp"
#include "perimeter/curve/curve.hpp"

namespace perimeter::report {

/// The rectangle of the (x, y) plane searched [m].
struct TraceBox {
  double x0 = -4.0;
  double x1 = 4.0;
  double y0 = -4.0;
  double y1 = 4.0;
};

struct TraceParams {
  int cells = 400;            ///< grid cells along the longer side of the box (>= 4)
  int newton_iterations = 8;  ///< projection steps onto alpha1 = 0 per point
};

/// One connected piece of Gamma inside the box: a closed loop, or an open
/// polyline where Gamma leaves the box. Points in order along the curve.
struct CurvePolyline {
  std::vector<Vec3> points;  ///< on Gamma [m]; a closed loop does not repeat its first point
  bool closed = false;
};

/// Every piece of Gamma within `box`, in a deterministic order. Throws
/// perimeter::InputError when the box is empty or not finite.
std::vector<CurvePolyline> trace_curve(const curve::Curve& curve, const TraceBox& box, const TraceParams& params = {});

/// Writes `component,x,y,z` rows (full precision); a closed loop ends with a
/// copy of its first point, so that drawing the rows in order closes it.
void write_curve_csv(const std::filesystem::path& path, const std::vector<CurvePolyline>& pieces);

}  // namespace perimeter::report
