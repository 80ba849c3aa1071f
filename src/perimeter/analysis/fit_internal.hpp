// SPDX-License-Identifier: MIT
// Helpers shared by the files of `perimeter fit` (private to perimeter_analysis):
// the number formats of its messages and YAML, and the xy projection.
#pragma once

#include <cstdio>
#include <string>

#include "perimeter/analysis/level_set.hpp"  // Vec2
#include "perimeter/core/types.hpp"

namespace perimeter::analysis::fit_detail {

inline std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
inline std::string fmt(double v, int prec = 4) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", prec, v);
  return b;
}
inline std::string pt2(const Vec2& p) { return "(" + fmt(p.x(), 6) + ", " + fmt(p.y(), 6) + ")"; }

inline Vec2 xy(const Vec3& p) { return {p.x(), p.y()}; }

}  // namespace perimeter::analysis::fit_detail
