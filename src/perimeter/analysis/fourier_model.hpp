// SPDX-License-Identifier: MIT
// The model of fit.hpp (private to perimeter_analysis): alpha1 = kappa (s W - 1)
// with W = c0 + q^N P(theta) + q^(N+1) O(theta) (eq. (3)) and Phi a blended
// Fourier series (eq. (2)), in the frame of the centre; the blend order that
// keeps alpha1 increasing along every ray, and the model written as
// expressions. Fitted by least_squares.hpp.
#pragma once

#include <Eigen/Dense>
#include <cmath>
#include <string>
#include <vector>

#include "perimeter/analysis/level_set.hpp"  // Vec2
#include "perimeter/core/types.hpp"

namespace perimeter::analysis::fit_detail {

constexpr int kAngles = 4096;  // angles at which the condition P >= (1 + 1/N)|O| is checked
constexpr int kMaxHarmonic = 40;  // FitParams::harmonics and max_harmonics are at most 40

// cos(k theta_j) and sin(k theta_j) at theta_j = j (2 pi / kAngles), k = 1 ..
// kMaxHarmonic: computed once, as std::cos(k * theta_j) (the same bits), so
// that the checks at every angle (blend_order, the minimum of W) cost
// multiply-adds instead of 2 K sincos per angle.
struct AngleGrid {
  std::vector<double> c, s;  // [j * kMaxHarmonic + k - 1]
  double cos_at(int k, int j) const { return c[static_cast<std::size_t>(j * kMaxHarmonic + k - 1)]; }
  double sin_at(int k, int j) const { return s[static_cast<std::size_t>(j * kMaxHarmonic + k - 1)]; }
};
const AngleGrid& angle_grid();

// Fourier coefficients: beta[0] constant, beta[2k-1] cos k theta, beta[2k] sin k theta.
struct Fourier {
  int K = 0;
  Eigen::VectorXd beta;
  double even(double th) const {  // constant + even harmonics
    double v = beta[0];
    for (int k = 2; k <= K; k += 2) v += beta[2 * k - 1] * std::cos(k * th) + beta[2 * k] * std::sin(k * th);
    return v;
  }
  double odd(double th) const {
    double v = 0;
    for (int k = 1; k <= K; k += 2) v += beta[2 * k - 1] * std::cos(k * th) + beta[2 * k] * std::sin(k * th);
    return v;
  }
  // even(theta_j) and odd(theta_j) at the grid's angle j (AngleGrid): the same bits.
  double even_at(const AngleGrid& g, int j) const {
    double v = beta[0];
    for (int k = 2; k <= K; k += 2) v += beta[2 * k - 1] * g.cos_at(k, j) + beta[2 * k] * g.sin_at(k, j);
    return v;
  }
  double odd_at(const AngleGrid& g, int j) const {
    double v = 0;
    for (int k = 1; k <= K; k += 2) v += beta[2 * k - 1] * g.cos_at(k, j) + beta[2 * k] * g.sin_at(k, j);
    return v;
  }
  // sum over harmonics of the given parity of k (|a_k| + |b_k|): a bound on |d/dtheta|
  double lipschitz(int parity) const {
    double v = 0;
    for (int k = 1; k <= K; ++k)
      if (k % 2 == parity) v += k * (std::abs(beta[2 * k - 1]) + std::abs(beta[2 * k]));
    return v;
  }
};

struct Sample {
  double s = 0, th = 0, r = 0;  // scaled squared radius, angle about c, scaled radius
  double w = 0;                 // arc weight (sums to 1)
  double z = 0;                 // scaled height (z - zc) / L
  // cos(k th), sin(k th) at [2 (k - 1)], [2 (k - 1) + 1], k = 1 .. K of the
  // largest model tried (set_trig): A1's row, partials and value read them
  // instead of calling std::cos/std::sin (the same bits) at every iteration.
  std::vector<double> cs;
  void set_trig(int K) {
    cs.resize(static_cast<std::size_t>(2 * K));
    for (int k = 1; k <= K; ++k) {
      cs[static_cast<std::size_t>(2 * k - 2)] = std::cos(k * th);
      cs[static_cast<std::size_t>(2 * k - 1)] = std::sin(k * th);
    }
  }
};

struct A1 {
  Fourier f;
  int N = 2;
  double c0 = 0, e2 = 0;
  // F = c0 s + s q^N P + s q^(N+1) O - 1 (scaled, kappa = 1); its basis row,
  // at the scaled squared radius s on sample p's ray (p.cs: cos/sin(k th)).
  void row(double s, const Sample& p, Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> out) const {
    const double q2 = s / (s + e2), qN = std::pow(q2, 0.5 * N), qN1 = qN * std::sqrt(q2);
    out[0] = s * qN;
    for (int k = 1; k <= f.K; ++k) {
      const double g = s * (k % 2 == 0 ? qN : qN1);
      out[2 * k - 1] = g * p.cs[static_cast<std::size_t>(2 * k - 2)];
      out[2 * k] = g * p.cs[static_cast<std::size_t>(2 * k - 1)];
    }
  }
  // Partial derivatives of F in scaled units at s on p's ray: dF/dr, with
  // d/dr (s q^n) = r q^n (2 + n (1 - q^2)), and dF/dtheta.
  void partials(double s, const Sample& p, double& Fr, double& Ft) const {
    const double r = std::sqrt(s), q2 = s / (s + e2);
    const double qN = std::pow(q2, 0.5 * N), qN1 = qN * std::sqrt(q2);
    const double dN = r * qN * (2.0 + N * (1.0 - q2)), dN1 = r * qN1 * (2.0 + (N + 1) * (1.0 - q2));
    Fr = 2.0 * c0 * r + dN * f.beta[0];
    Ft = 0.0;
    for (int k = 1; k <= f.K; ++k) {
      const double a = f.beta[2 * k - 1], b = f.beta[2 * k];
      const double c = p.cs[static_cast<std::size_t>(2 * k - 2)], sn = p.cs[static_cast<std::size_t>(2 * k - 1)];
      Fr += (k % 2 == 0 ? dN : dN1) * (a * c + b * sn);
      Ft += s * (k % 2 == 0 ? qN : qN1) * k * (-a * sn + b * c);
    }
  }
  double grad_norm(double s, const Sample& p) const {
    double Fr = 0, Ft = 0;
    partials(s, p, Fr, Ft);
    return std::hypot(Fr, Ft / std::sqrt(s));
  }
  double value(double s, const Sample& p) const {
    Eigen::RowVectorXd rw(2 * f.K + 1);
    row(s, p, rw);
    return c0 * s + rw.dot(f.beta) - 1.0;
  }
};

struct Model {
  A1 a1;
  Fourier ph;
  int M = 0;
  double eh2 = 0;
  std::string alpha1, phi;
  double kappa = 1;
};

struct Frame {
  Vec2 c;
  double L = 1, zc = 0, s_min = 1;
};

// Smallest even N >= n_min with N P - (N+1)|O| > 0 at every angle (0 if P <= |O|
// somewhere, -1 beyond the largest order tried); *worst_margin: min P - |O|.
int blend_order(const Fourier& f, int n_min, double* worst_margin);
// alpha1 (eq. (3)) and Phi (eq. (2)) as expressions in x, y (the grammar of DESIGN.md).
std::string a1_text(const A1& m, const Frame& F, double kappa);
std::string phi_text(const Fourier& f, int M, double eh2, const Frame& F);

}  // namespace perimeter::analysis::fit_detail
