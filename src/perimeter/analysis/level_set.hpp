// SPDX-License-Identifier: MIT
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <vector>

#include "perimeter/curve/planar_function.hpp"

namespace perimeter::analysis {

using Vec2 = Eigen::Vector2d;

/// An axis-aligned rectangle of the xy plane [m].
struct Box {
  double x0 = -1, y0 = -1, x1 = 1, y1 = 1;
  double width() const noexcept { return x1 - x0; }
  double height() const noexcept { return y1 - y0; }
  bool contains(const Vec2& p) const noexcept { return p.x() >= x0 && p.x() <= x1 && p.y() >= y0 && p.y() <= y1; }
};

/// Values of a planar function on the nodes of a regular grid over a box
/// (node (i, j) at (x0 + i h, y0 + j h), i = 0..nx, j = 0..ny).
struct Grid {
  Box box;
  int nx = 0, ny = 0;
  double h = 0.0;
  std::vector<double> value;  ///< (nx + 1) (ny + 1) values, row j, column i
  std::size_t non_finite = 0; ///< nodes where the function is not finite

  double at(int i, int j) const noexcept { return value[static_cast<std::size_t>(j) * (nx + 1) + i]; }
  Vec2 node(int i, int j) const noexcept { return {box.x0 + i * h, box.y0 + j * h}; }
};

/// Samples f on a grid of about `cells` cells along the longer side.
Grid sample_grid(const curve::PlanarFunction& f, const Box& box, int cells);

/// One connected piece of the level set {f = 0}.
struct LevelComponent {
  std::vector<Vec2> points;  ///< in order along the piece, each projected onto f = 0 (Newton)
  bool closed = false;       ///< a loop that does not reach the box boundary
  bool touches_box = false;  ///< an open branch: reaches the boundary of the box
  double length = 0.0;       ///< xy length of the polyline [m]
};

/// The level set {f = 0} inside a box, traced by marching squares on the
/// grid (saddle cells resolved with the value of f at the cell centre) and
/// refined by Newton projection onto f = 0 with the exact gradient.
struct LevelSet {
  std::vector<LevelComponent> components;
  double min_grad = 0.0;   ///< min |grad f| over the traced points
  Vec2 min_grad_point{0, 0};
  double median_grad = 0.0;
};

LevelSet trace_level_set(const curve::PlanarFunction& f, const Grid& grid);

/// Newton projection of p onto {f = 0} along the gradient; returns p when
/// it does not converge within max_step of p.
Vec2 project_to_zero(const curve::PlanarFunction& f, const Vec2& p, double max_step, bool* converged = nullptr);

}  // namespace perimeter::analysis
