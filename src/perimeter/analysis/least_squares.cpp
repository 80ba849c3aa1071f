// SPDX-License-Identifier: MIT
// Least squares for `perimeter fit`: the regularised weighted solve (QR with
// column pivoting, a roughness penalty) and the reweighted fit of alpha1's
// Fourier part, whose residual approximates the distance to Gamma.
#include "perimeter/analysis/least_squares.hpp"

#include <algorithm>
#include <cmath>

namespace perimeter::analysis::fit_detail {

// Regularised weighted least squares: rows A, right side y, weights sw (sqrt),
// roughness penalty lambda k^4 (a_k^2 + b_k^2).
Eigen::VectorXd solve_ls(const Eigen::MatrixXd& A, const Eigen::VectorXd& y, const Eigen::VectorXd& sw, int K,
                         double lambda) {
  const Eigen::Index n = A.rows(), m = A.cols();
  Eigen::MatrixXd M = Eigen::MatrixXd::Zero(n + 2 * K, m);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(n + 2 * K);
  M.topRows(n) = sw.asDiagonal() * A;
  b.head(n) = sw.cwiseProduct(y);
  const double sl = std::sqrt(std::max(lambda, 0.0));
  for (int k = 1; k <= K; ++k) {
    M(n + 2 * k - 2, 2 * k - 1) = sl * k * k;
    M(n + 2 * k - 1, 2 * k) = sl * k * k;
  }
  return M.colPivHouseholderQr().solve(b);
}

// Fits alpha1's Fourier part for fixed c0, N, e2 (three reweighted passes so
// that the residual approximates the distance F / |grad F|).
void fit_a1(A1& m, const std::vector<Sample>& S, double lambda) {
  const Eigen::Index n = static_cast<Eigen::Index>(S.size());
  Eigen::MatrixXd A(n, 2 * m.f.K + 1);
  Eigen::VectorXd y(n), sw(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    m.row(S[i].s, S[i], A.row(i));
    y[i] = 1.0 - m.c0 * S[i].s;
    sw[i] = std::sqrt(S[i].w) * S[i].r / 2.0;  // first pass: |grad F| ~ 2 / r
  }
  for (int pass = 0; pass < 3; ++pass) {
    m.f.beta = solve_ls(A, y, sw, m.f.K, lambda);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double g = m.grad_norm(S[i].s, S[i]);
      sw[i] = std::sqrt(S[i].w) / std::max(g, 1e-6);
    }
  }
}

}  // namespace perimeter::analysis::fit_detail
