// SPDX-License-Identifier: MIT
// Helpers shared by the files of `perimeter fit` (private to perimeter_analysis):
// the number formats of its messages and YAML, and the xy projection.
#pragma once

#include <charconv>
#include <cstdio>
#include <string>
#include <vector>

#include "perimeter/analysis/fit.hpp"
#include "perimeter/analysis/level_set.hpp"  // Vec2
#include "perimeter/core/format.hpp"
#include "perimeter/core/types.hpp"

namespace perimeter::analysis::fit_detail {

// The numbers of fit's messages and output (core/format.hpp): %.17g, %.*g,
// and the shortest text that reads back as v (0.2, not 0.20000000000000001).
inline std::string num(double v) { return format::general(v, 17); }
inline std::string fmt(double v, int prec = 4) { return format::general(v, prec); }
inline std::string shortest(double v) { return format::shortest(v); }
inline std::string pt2(const Vec2& p) { return "(" + fmt(p.x(), 6) + ", " + fmt(p.y(), 6) + ")"; }

inline Vec2 xy(const Vec3& p) { return {p.x(), p.y()}; }

// The blob model for outlines that are not star-shaped (fit_blobs.cpp):
// `order` the samples counter-clockwise; `res` carries what fit_curve found
// so far (ordering, notes).
FitResult fit_blobs(const std::vector<SitePoint>& pts, const std::vector<std::size_t>& order, const FitParams& params,
                    const std::string& source, FitResult res);

}  // namespace perimeter::analysis::fit_detail
