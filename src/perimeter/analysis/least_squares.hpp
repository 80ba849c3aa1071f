// SPDX-License-Identifier: MIT
// The least-squares fits of `perimeter fit` (private to perimeter_analysis):
// a regularised weighted solve, and alpha1's Fourier part fitted to the samples.
#pragma once

#include <vector>

#include <Eigen/Dense>

#include "perimeter/analysis/fourier_model.hpp"

namespace perimeter::analysis::fit_detail {

// min |sw (A beta - y)|^2 + lambda sum_k k^4 (a_k^2 + b_k^2) over the 2K + 1 coefficients.
Eigen::VectorXd solve_ls(const Eigen::MatrixXd& A, const Eigen::VectorXd& y, const Eigen::VectorXd& sw, int K,
                         double lambda);
// m.f.beta fitted for m's c0, N and e2 (the residual: the distance F / |grad F|).
void fit_a1(A1& m, const std::vector<Sample>& S, double lambda);

}  // namespace perimeter::analysis::fit_detail
