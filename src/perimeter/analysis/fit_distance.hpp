// SPDX-License-Identifier: MIT
// The distance of the samples to a fitted Gamma (private to perimeter_analysis).
#pragma once

#include <vector>

#include "perimeter/analysis/fit.hpp"
#include "perimeter/analysis/fourier_model.hpp"
#include "perimeter/core/types.hpp"
#include "perimeter/curve/planar_function.hpp"

namespace perimeter::analysis::fit_detail {

struct Distances {
  std::vector<double> d;
  std::vector<Vec3> nearest;
  std::vector<Vec3> loop;
  std::vector<double> loop_th;
};

// Gamma sampled densely (counter-clockwise, `loop`) and, for every sample, its
// nearest point of Gamma and the 3D distance to it.
Distances distances(const curve::PlanarFunction& a1, const curve::PlanarFunction& ph, const Frame& F,
                    const std::vector<SitePoint>& pts);

}  // namespace perimeter::analysis::fit_detail
