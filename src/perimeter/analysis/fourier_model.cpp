// SPDX-License-Identifier: MIT
// The model of fit.hpp as numbers and as text: homogeneous polynomials in
// (u, v) for the harmonics, the blend order N that keeps alpha1 increasing
// along every ray, and alpha1 (eq. (3)) and Phi (eq. (2)) written as
// expressions that curve::Expression compiles.
#include "perimeter/analysis/fourier_model.hpp"

#include <algorithm>
#include <limits>

#include "perimeter/analysis/fit_internal.hpp"

namespace perimeter::analysis::fit_detail {

namespace {

constexpr int kMaxBlendOrder = 120;

// A homogeneous polynomial of degree n in (u, v): c[j] multiplies u^(n-j) v^j.
using Homog = std::vector<double>;

double binom(int n, int k) {
  double r = 1;
  for (int i = 1; i <= k; ++i) r = r * (n - k + i) / i;
  return r;
}
Homog mul(const Homog& a, const Homog& b) {
  Homog r(a.size() + b.size() - 1, 0.0);
  for (std::size_t i = 0; i < a.size(); ++i)
    for (std::size_t j = 0; j < b.size(); ++j) r[i + j] += a[i] * b[j];
  return r;
}
// s^m = (u^2 + v^2)^m
Homog s_pow(int m) {
  Homog r(static_cast<std::size_t>(2 * m + 1), 0.0);
  for (int i = 0; i <= m; ++i) r[static_cast<std::size_t>(2 * i)] = binom(m, i);
  return r;
}
// a Re(z^k) + b Im(z^k), z = u + i v: r^k (a cos k theta + b sin k theta).
Homog harmonic(int k, double a, double b) {
  Homog r(static_cast<std::size_t>(k + 1), 0.0);
  for (int j = 0; j <= k; ++j) {
    const double c = binom(k, j);
    switch (j % 4) {
      case 0: r[j] = a * c; break;
      case 1: r[j] = b * c; break;
      case 2: r[j] = -a * c; break;
      default: r[j] = -b * c; break;
    }
  }
  return r;
}
void add_to(Homog& acc, const Homog& h) {
  if (acc.size() < h.size()) acc.resize(h.size(), 0.0);
  for (std::size_t i = 0; i < h.size(); ++i) acc[i] += h[i];
}

// Text of sum_j c_j U^(n-j) V^j, Horner in V: c0 U^n + V (c1 U^(n-1) + V (...)).
std::string homog_text(const Homog& c, const std::string& U, const std::string& V) {
  const int n = static_cast<int>(c.size()) - 1;
  std::string inner = num(c[static_cast<std::size_t>(n)]);
  for (int j = n - 1; j >= 0; --j) {
    const int e = n - j;
    std::string term;
    if (c[static_cast<std::size_t>(j)] != 0.0)
      term = num(c[static_cast<std::size_t>(j)]) + "*" + U + (e == 1 ? "" : "^" + std::to_string(e)) + "+";
    inner = term + V + "*(" + inner + ")";
  }
  return inner;
}

std::string u_text(const Frame& F, char var, double c) {
  std::string s = "((";
  s += var;
  s += c >= 0 ? "-" + num(c) : "+" + num(-c);
  return s + ")/" + num(F.L) + ")";
}

}  // namespace

const AngleGrid& angle_grid() {
  static const AngleGrid grid = [] {
    AngleGrid g;
    g.c.resize(static_cast<std::size_t>(kAngles) * kMaxHarmonic);
    g.s.resize(g.c.size());
    const double h = 2.0 * M_PI / kAngles;
    for (int j = 0; j < kAngles; ++j) {
      const double th = j * h;
      for (int k = 1; k <= kMaxHarmonic; ++k) {
        const auto at = static_cast<std::size_t>(j * kMaxHarmonic + k - 1);
        g.c[at] = std::cos(k * th);
        g.s[at] = std::sin(k * th);
      }
    }
    return g;
  }();
  return grid;
}

// Smallest even N >= n_min with N P - (N+1)|O| > 0 at every angle, the gap
// between the checked angles covered by the Lipschitz bound; 0 if P <= |O| somewhere.
int blend_order(const Fourier& f, int n_min, double* worst_margin) {
  const double h = 2.0 * M_PI / kAngles;
  double min_gap = std::numeric_limits<double>::infinity(), max_ratio = 0.0;
  std::vector<double> P(kAngles), O(kAngles);
  const AngleGrid& g = angle_grid();
  for (int j = 0; j < kAngles; ++j) {
    P[j] = f.even_at(g, j);  // = f.even(j * h), bit for bit
    O[j] = f.odd_at(g, j);
    min_gap = std::min(min_gap, P[j] - std::abs(O[j]));
  }
  if (worst_margin) *worst_margin = min_gap;
  const double LP = f.lipschitz(0), LO = f.lipschitz(1);
  if (!(min_gap > 0)) return 0;
  for (int j = 0; j < kAngles; ++j) max_ratio = std::max(max_ratio, std::abs(O[j]) / (P[j] - std::abs(O[j])));
  int N = std::max(n_min, 2 * static_cast<int>(std::ceil(0.5 * max_ratio)));
  N += N % 2;
  for (; N <= kMaxBlendOrder; N += 2) {
    double mmin = std::numeric_limits<double>::infinity();
    for (int j = 0; j < kAngles; ++j) mmin = std::min(mmin, N * P[j] - (N + 1) * std::abs(O[j]));
    if (mmin - 0.5 * h * (N * LP + (N + 1) * LO) > 0) return N;
  }
  return -1;
}

std::string a1_text(const A1& m, const Frame& F, double kappa) {
  const std::string U = u_text(F, 'x', F.c.x()), V = u_text(F, 'y', F.c.y());
  const std::string S = "(" + U + "^2+" + V + "^2)";
  const int K = m.f.K, Ke = K - K % 2, Ko = K % 2 ? K : K - 1;
  Homog He = mul(Homog{m.f.beta[0]}, s_pow(Ke / 2)), Ho;
  for (int k = 1; k <= K; ++k) {
    const Homog h = harmonic(k, m.f.beta[2 * k - 1], m.f.beta[2 * k]);
    if (k % 2 == 0) add_to(He, mul(h, s_pow((Ke - k) / 2)));
    else add_to(Ho, mul(h, s_pow((Ko - k) / 2)));
  }
  const int m1 = 1 + (m.N - Ke) / 2, m2 = (m.N + 3 - Ko) / 2;
  const std::string den = "(" + S + "+" + num(m.e2) + ")";
  std::string t = num(kappa) + "*(" + num(m.c0) + "*" + S;
  // eq. (3): W = c0 + q^N P + q^(N+1) O, alpha1 = kappa (s W - 1)
  t += "+" + S + "^" + std::to_string(m1) + "*(" + homog_text(He, U, V) + ")/" + den + "^" + std::to_string(m.N / 2);
  if (!Ho.empty())
    t += "+" + S + (m2 == 1 ? "" : "^" + std::to_string(m2)) + "*(" + homog_text(Ho, U, V) + ")/" + den + "^" +
         num(0.5 * (m.N + 1));
  return t + "-1)";
}

std::string phi_text(const Fourier& f, int M, double eh2, const Frame& F) {
  const std::string U = u_text(F, 'x', F.c.x()), V = u_text(F, 'y', F.c.y());
  const std::string S = "(" + U + "^2+" + V + "^2)";
  const int K = f.K;
  Homog Ge, Go;
  for (int k = 1; k <= K; ++k) {
    const Homog h = harmonic(k, f.beta[2 * k - 1], f.beta[2 * k]);
    if (k % 2 == 0) add_to(Ge, mul(h, s_pow((M - k) / 2)));
    else add_to(Go, mul(h, s_pow((M + 1 - k) / 2)));
  }
  const std::string den = "(" + S + "+" + num(eh2) + ")";
  // eq. (2): z = Phi on Gamma; Phi = zc + L (h0 + q^M Ph + q^(M+1) Oh)
  std::string t = num(F.zc) + "+" + num(F.L) + "*(" + num(f.beta[0]);
  if (!Ge.empty()) t += "+(" + homog_text(Ge, U, V) + ")/" + den + "^" + std::to_string(M / 2);
  if (!Go.empty()) t += "+(" + homog_text(Go, U, V) + ")/" + den + "^" + num(0.5 * (M + 1));
  return t + ")";
}

}  // namespace perimeter::analysis::fit_detail
