// SPDX-License-Identifier: MIT
// Planar polygon geometry for `perimeter fit` (private to perimeter_analysis):
// the polygon through the samples (simple? a tour that is), its area, its
// simplification, and its kernel (the centres that see the whole polygon).
#pragma once

#include <cstddef>
#include <vector>

#include "perimeter/analysis/level_set.hpp"  // Vec2
#include "perimeter/core/types.hpp"

namespace perimeter::analysis::fit_detail {

// Whether the closed polygon through p in `order` is simple (no two non-adjacent
// edges touch); if not, *ea and *eb are two edges that touch.
bool is_simple(const std::vector<Vec2>& p, const std::vector<std::size_t>& order, std::size_t* ea = nullptr,
               std::size_t* eb = nullptr);
// A tour through p without crossing edges (nearest neighbour, then 2-opt).
std::vector<std::size_t> tour(const std::vector<Vec2>& p);
// > 0 when the closed polygon runs counter-clockwise.
double signed_area(const std::vector<Vec2>& p, const std::vector<std::size_t>& order);
// Douglas-Peucker within tol: the indices into `order` that are kept.
std::vector<std::size_t> simplify(const std::vector<Vec2>& p, const std::vector<std::size_t>& order, double tol);

struct EdgeLine {
  Vec2 n;         // unit inward normal (polygon counter-clockwise)
  double b;       // n . x >= b on the inner side
  std::size_t i;  // first vertex (index into the kept vertices)
};

// The kernel of the polygon of `edges` (within the box lo..hi) shrunk by t.
std::vector<Vec2> kernel(const std::vector<EdgeLine>& edges, const Vec2& lo, const Vec2& hi, double t);
// Centroid of a convex polygon (the mean of its vertices when it has no area).
Vec2 centroid(const std::vector<Vec2>& K);

}  // namespace perimeter::analysis::fit_detail
