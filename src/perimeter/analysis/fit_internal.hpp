// SPDX-License-Identifier: MIT
// Helpers shared by the files of `perimeter fit` (private to perimeter_analysis):
// the number formats of its messages and YAML, and the xy projection.
#pragma once

#include <charconv>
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
// The shortest text that reads back as v (std::to_chars): 0.2, not 0.20000000000000001.
inline std::string shortest(double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  return std::string(b, r.ptr);
}
inline std::string pt2(const Vec2& p) { return "(" + fmt(p.x(), 6) + ", " + fmt(p.y(), 6) + ")"; }

inline Vec2 xy(const Vec3& p) { return {p.x(), p.y()}; }

}  // namespace perimeter::analysis::fit_detail
