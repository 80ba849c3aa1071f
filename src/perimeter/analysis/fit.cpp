// SPDX-License-Identifier: MIT
// Curves from sample points (issue 5): alpha1 and Phi of eqs. (2)-(3) fitted
// to samples of a closed 3D curve. The method and its guarantees are written
// down in docs/curve_tools.md; fit.hpp states the form.
#include "perimeter/analysis/fit.hpp"

#include <Eigen/Dense>
#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>

#include "perimeter/analysis/capacity.hpp"
#include "perimeter/core/error.hpp"
#include "perimeter/io/csv_fields.hpp"
#include "perimeter/curve/expression.hpp"
#include "perimeter/curve/expression_function.hpp"

namespace perimeter::analysis {

namespace {

constexpr std::size_t kMinPoints = 6;
constexpr std::size_t kMaxPoints = 5000;
// e^2 = gamma s_min / N: the harmonics fade in q^N ~ exp(-gamma s_min / (2 s)),
// so they are at ~99.5% of their strength on Gamma and vanish inside
// r ~ sqrt(gamma) r_min about the centre.
constexpr double kGammaA1 = 0.01;
constexpr double kGammaPhi = 0.05;
constexpr int kMaxBlendOrder = 120;
constexpr int kAngles = 4096;  // angles at which the condition P >= (1 + 1/N)|O| is checked

std::string num(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.17g", v);
  return b;
}
std::string fmt(double v, int prec = 4) {
  char b[40];
  std::snprintf(b, sizeof b, "%.*g", prec, v);
  return b;
}
std::string pt2(const Vec2& p) { return "(" + fmt(p.x(), 6) + ", " + fmt(p.y(), 6) + ")"; }


double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }
Vec2 xy(const Vec3& p) { return {p.x(), p.y()}; }

// ---------------------------------------------------------------- polygons

// Whether segments ab and cd share a point.
bool segments_touch(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d) {
  const double d1 = cross2(b - a, c - a), d2 = cross2(b - a, d - a);
  const double d3 = cross2(d - c, a - c), d4 = cross2(d - c, b - c);
  if (((d1 > 0 && d2 < 0) || (d1 < 0 && d2 > 0)) && ((d3 > 0 && d4 < 0) || (d3 < 0 && d4 > 0))) return true;
  auto on = [](const Vec2& p, const Vec2& q, const Vec2& r) {  // r on segment pq, given collinear
    return std::min(p.x(), q.x()) <= r.x() && r.x() <= std::max(p.x(), q.x()) && std::min(p.y(), q.y()) <= r.y() &&
           r.y() <= std::max(p.y(), q.y());
  };
  return (d1 == 0 && on(a, b, c)) || (d2 == 0 && on(a, b, d)) || (d3 == 0 && on(c, d, a)) || (d4 == 0 && on(c, d, b));
}

// A closed polygon through pts in `order` is simple: no two non-adjacent edges touch.
bool is_simple(const std::vector<Vec2>& p, const std::vector<std::size_t>& order, std::size_t* ea = nullptr,
               std::size_t* eb = nullptr) {
  const std::size_t n = order.size();
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2 &a = p[order[i]], &b = p[order[(i + 1) % n]];
    const Vec2 lo = a.cwiseMin(b), hi = a.cwiseMax(b);
    for (std::size_t j = i + 2; j < n; ++j) {
      if (i == 0 && j == n - 1) continue;  // adjacent through the closing edge
      const Vec2 &c = p[order[j]], &d = p[order[(j + 1) % n]];
      if (std::max(c.x(), d.x()) < lo.x() || std::min(c.x(), d.x()) > hi.x() || std::max(c.y(), d.y()) < lo.y() ||
          std::min(c.y(), d.y()) > hi.y())
        continue;
      if (segments_touch(a, b, c, d)) {
        if (ea) *ea = i;
        if (eb) *eb = j;
        return false;
      }
    }
  }
  return true;
}

// Nearest-neighbour tour, then 2-opt until no exchange shortens it (a
// 2-opt-optimal Euclidean tour has no crossing edges).
std::vector<std::size_t> tour(const std::vector<Vec2>& p) {
  const std::size_t n = p.size();
  std::vector<std::size_t> t{0};
  std::vector<char> used(n, 0);
  used[0] = 1;
  for (std::size_t k = 1; k < n; ++k) {
    const Vec2& a = p[t.back()];
    std::size_t best = n;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < n; ++j)
      if (!used[j] && (p[j] - a).squaredNorm() < bd) { bd = (p[j] - a).squaredNorm(); best = j; }
    used[best] = 1;
    t.push_back(best);
  }
  auto d = [&](std::size_t i, std::size_t j) { return (p[t[i]] - p[t[j]]).norm(); };
  for (int pass = 0; pass < 200; ++pass) {
    bool improved = false;
    for (std::size_t i = 0; i + 2 < n; ++i) {
      for (std::size_t j = i + 2; j < n; ++j) {
        if (i == 0 && j == n - 1) continue;
        const std::size_t jn = (j + 1) % n;
        const double delta = d(i, j) + d(i + 1, jn) - d(i, i + 1) - d(j, jn);
        if (delta < -1e-12 * (d(i, i + 1) + d(j, jn))) {
          std::reverse(t.begin() + static_cast<std::ptrdiff_t>(i + 1), t.begin() + static_cast<std::ptrdiff_t>(j + 1));
          improved = true;
        }
      }
    }
    if (!improved) break;
  }
  return t;
}

double signed_area(const std::vector<Vec2>& p, const std::vector<std::size_t>& order) {
  double a = 0.0;
  for (std::size_t i = 0; i < order.size(); ++i) a += cross2(p[order[i]], p[order[(i + 1) % order.size()]]);
  return 0.5 * a;
}

// Douglas-Peucker on the closed polygon: indices into `order` that are kept.
std::vector<std::size_t> simplify(const std::vector<Vec2>& p, const std::vector<std::size_t>& order, double tol) {
  const std::size_t n = order.size();
  std::size_t far = 0;
  double fd = -1;
  for (std::size_t i = 0; i < n; ++i)
    if ((p[order[i]] - p[order[0]]).squaredNorm() > fd) { fd = (p[order[i]] - p[order[0]]).squaredNorm(); far = i; }
  std::vector<char> keep(n, 0);
  keep[0] = keep[far] = 1;
  std::vector<std::pair<std::size_t, std::size_t>> stack{{0, far}, {far, n}};
  while (!stack.empty()) {
    const auto [a, b] = stack.back();
    stack.pop_back();
    if (b <= a + 1) continue;
    const Vec2 pa = p[order[a]], pb = p[order[b % n]];
    const Vec2 e = pb - pa;
    const double el = e.norm();
    std::size_t best = a;
    double bd = -1;
    for (std::size_t i = a + 1; i < b; ++i) {
      const Vec2 q = p[order[i]] - pa;
      const double dist = el > 0 ? std::abs(cross2(e, q)) / el : q.norm();
      if (dist > bd) { bd = dist; best = i; }
    }
    if (bd > tol) {
      keep[best] = 1;
      stack.push_back({a, best});
      stack.push_back({best, b});
    }
  }
  std::vector<std::size_t> out;
  for (std::size_t i = 0; i < n; ++i)
    if (keep[i]) out.push_back(i);
  return out;
}

// Convex polygon clipped to {n . x >= b}.
std::vector<Vec2> clip(const std::vector<Vec2>& P, const Vec2& nrm, double b) {
  std::vector<Vec2> out;
  const std::size_t m = P.size();
  for (std::size_t i = 0; i < m; ++i) {
    const Vec2 &a = P[i], &c = P[(i + 1) % m];
    const double da = nrm.dot(a) - b, dc = nrm.dot(c) - b;
    if (da >= 0) out.push_back(a);
    if ((da >= 0) != (dc >= 0)) out.push_back(a + da / (da - dc) * (c - a));
  }
  return out;
}

struct EdgeLine {
  Vec2 n;         // unit inward normal (polygon counter-clockwise)
  double b;       // n . x >= b on the inner side
  std::size_t i;  // first vertex (index into the kept vertices)
};

// The kernel shrunk by t: {x : n_e . x >= b_e + t for every edge}.
std::vector<Vec2> kernel(const std::vector<EdgeLine>& edges, const Vec2& lo, const Vec2& hi, double t) {
  std::vector<Vec2> K{{lo.x(), lo.y()}, {hi.x(), lo.y()}, {hi.x(), hi.y()}, {lo.x(), hi.y()}};
  for (const auto& e : edges) {
    K = clip(K, e.n, e.b + t);
    if (K.size() < 3) return {};
  }
  return K;
}

Vec2 centroid(const std::vector<Vec2>& K) {
  double A = 0;
  Vec2 c(0, 0);
  for (std::size_t i = 0; i < K.size(); ++i) {
    const Vec2 &a = K[i], &b = K[(i + 1) % K.size()];
    const double w = cross2(a, b);
    A += w;
    c += w * (a + b);
  }
  if (std::abs(A) < 1e-300) {
    Vec2 m(0, 0);
    for (const auto& k : K) m += k;
    return m / static_cast<double>(K.size());
  }
  return c / (3.0 * A);
}

// ---------------------------------------------------- homogeneous polynomials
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

// ------------------------------------------------------------- the model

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
};

struct A1 {
  Fourier f;
  int N = 2;
  double c0 = 0, e2 = 0;
  // F = c0 s + s q^N P + s q^(N+1) O - 1 (scaled, kappa = 1); its basis row.
  void row(double s, double th, Eigen::Ref<Eigen::RowVectorXd, 0, Eigen::InnerStride<>> out) const {
    const double q2 = s / (s + e2), qN = std::pow(q2, 0.5 * N), qN1 = qN * std::sqrt(q2);
    out[0] = s * qN;
    for (int k = 1; k <= f.K; ++k) {
      const double g = s * (k % 2 == 0 ? qN : qN1);
      out[2 * k - 1] = g * std::cos(k * th);
      out[2 * k] = g * std::sin(k * th);
    }
  }
  // Partial derivatives of F in scaled units at (s, th): dF/dr, with
  // d/dr (s q^n) = r q^n (2 + n (1 - q^2)), and dF/dtheta.
  void partials(double s, double th, double& Fr, double& Ft) const {
    const double r = std::sqrt(s), q2 = s / (s + e2);
    const double qN = std::pow(q2, 0.5 * N), qN1 = qN * std::sqrt(q2);
    const double dN = r * qN * (2.0 + N * (1.0 - q2)), dN1 = r * qN1 * (2.0 + (N + 1) * (1.0 - q2));
    Fr = 2.0 * c0 * r + dN * f.beta[0];
    Ft = 0.0;
    for (int k = 1; k <= f.K; ++k) {
      const double a = f.beta[2 * k - 1], b = f.beta[2 * k], c = std::cos(k * th), sn = std::sin(k * th);
      Fr += (k % 2 == 0 ? dN : dN1) * (a * c + b * sn);
      Ft += s * (k % 2 == 0 ? qN : qN1) * k * (-a * sn + b * c);
    }
  }
  double grad_norm(double s, double th) const {
    double Fr = 0, Ft = 0;
    partials(s, th, Fr, Ft);
    return std::hypot(Fr, Ft / std::sqrt(s));
  }
  double value(double s, double th) const {
    Eigen::RowVectorXd rw(2 * f.K + 1);
    row(s, th, rw);
    return c0 * s + rw.dot(f.beta) - 1.0;
  }
};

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
    m.row(S[i].s, S[i].th, A.row(i));
    y[i] = 1.0 - m.c0 * S[i].s;
    sw[i] = std::sqrt(S[i].w) * S[i].r / 2.0;  // first pass: |grad F| ~ 2 / r
  }
  for (int pass = 0; pass < 3; ++pass) {
    m.f.beta = solve_ls(A, y, sw, m.f.K, lambda);
    for (Eigen::Index i = 0; i < n; ++i) {
      const double g = m.grad_norm(S[i].s, S[i].th);
      sw[i] = std::sqrt(S[i].w) / std::max(g, 1e-6);
    }
  }
}

// Smallest even N >= n_min with N P - (N+1)|O| > 0 at every angle, the gap
// between the checked angles covered by the Lipschitz bound; 0 if P <= |O| somewhere.
int blend_order(const Fourier& f, int n_min, double* worst_margin) {
  const double h = 2.0 * M_PI / kAngles;
  double min_gap = std::numeric_limits<double>::infinity(), max_ratio = 0.0;
  std::vector<double> P(kAngles), O(kAngles);
  for (int j = 0; j < kAngles; ++j) {
    const double th = j * h;
    P[j] = f.even(th);
    O[j] = f.odd(th);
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

std::string u_text(const Frame& F, char var, double c) {
  std::string s = "((";
  s += var;
  s += c >= 0 ? "-" + num(c) : "+" + num(-c);
  return s + ")/" + num(F.L) + ")";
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

// Root of alpha1 along the ray c + r (cos th, sin th): alpha1 increases along
// every ray (fit.hpp), so bracket and safeguarded Newton find the one root.
double ray_root(const curve::PlanarFunction& a1, const Vec2& c, double L, double th) {
  const Vec2 d(std::cos(th), std::sin(th));
  double lo = 0.0, hi = L;
  for (int i = 0; i < 80 && !(a1.eval_grad(c.x() + hi * d.x(), c.y() + hi * d.y()).value > 0); ++i) {
    lo = hi;
    hi *= 2.0;
  }
  double r = 0.5 * (lo + hi);
  for (int it = 0; it < 200; ++it) {
    const curve::PlanarGrad g = a1.eval_grad(c.x() + r * d.x(), c.y() + r * d.y());
    if (g.value == 0.0) return r;
    if (g.value < 0) lo = r; else hi = r;
    const double dr = g.dx * d.x() + g.dy * d.y();
    double rn = dr > 0 ? r - g.value / dr : 0.5 * (lo + hi);
    if (!(rn > lo && rn < hi)) rn = 0.5 * (lo + hi);
    if (std::abs(rn - r) <= 1e-15 * hi || hi - lo <= 1e-15 * hi) return rn;
    r = rn;
  }
  return r;
}

struct Distances {
  std::vector<double> d;
  std::vector<Vec3> nearest;
  std::vector<Vec3> loop;
  std::vector<double> loop_th;
};

Distances distances(const curve::PlanarFunction& a1, const curve::PlanarFunction& ph, const Frame& F,
                    const std::vector<SitePoint>& pts) {
  Distances D;
  const int M = static_cast<int>(std::clamp<std::size_t>(8 * pts.size(), 4096, 16384));
  auto at = [&](double th) { return gamma_at(a1, ph, F.c, F.L, th); };
  for (int j = 0; j < M; ++j) {
    const double th = 2.0 * M_PI * j / M;
    D.loop_th.push_back(th);
    D.loop.push_back(at(th));
  }
  const double h = 2.0 * M_PI / M;
  for (const auto& sp : pts) {
    std::size_t best = 0;
    double bd = std::numeric_limits<double>::infinity();
    for (std::size_t j = 0; j < D.loop.size(); ++j) {
      const double v = (D.loop[j] - sp.p).squaredNorm();
      if (v < bd) { bd = v; best = j; }
    }
    // golden section on [theta_j - h, theta_j + h] with exact points of Gamma
    double a = D.loop_th[best] - h, b = D.loop_th[best] + h;
    const double g = 0.5 * (std::sqrt(5.0) - 1.0);
    double x1 = b - g * (b - a), x2 = a + g * (b - a);
    double f1 = (at(x1) - sp.p).squaredNorm(), f2 = (at(x2) - sp.p).squaredNorm();
    for (int it = 0; it < 48; ++it) {
      if (f1 < f2) { b = x2; x2 = x1; f2 = f1; x1 = b - g * (b - a); f1 = (at(x1) - sp.p).squaredNorm(); }
      else { a = x1; x1 = x2; f1 = f2; x2 = a + g * (b - a); f2 = (at(x2) - sp.p).squaredNorm(); }
    }
    Vec3 q = at(0.5 * (a + b));
    if ((q - sp.p).squaredNorm() > bd) q = D.loop[best];
    D.nearest.push_back(q);
    D.d.push_back((q - sp.p).norm());
  }
  return D;
}

}  // namespace

void FitParams::validate() const {
  if (!(tolerance > 0) || !std::isfinite(tolerance)) throw InputError("fit: --tolerance must be a positive number");
  if (harmonics < 0 || harmonics > 40) throw InputError("fit: --harmonics must be in [1, 40] (0: automatic)");
  if (max_harmonics < 1 || max_harmonics > 40) throw InputError("fit: max_harmonics must be in [1, 40]");
  if (!(smoothing >= 0) || !std::isfinite(smoothing)) throw InputError("fit: --smoothing must be >= 0");
  if (!(max_gap > 1) || !std::isfinite(max_gap)) throw InputError("fit: --max-gap must be > 1");
}

std::vector<SitePoint> parse_site_csv(const std::string& text, const std::string& source) {
  std::vector<SitePoint> out;
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  bool first = true;
  auto fail = [&](const std::string& what) { throw InputError(source + ":" + std::to_string(line_no) + ": " + what); };
  while (std::getline(in, line)) {
    ++line_no;
    const std::string t = io::trim_field(line);
    if (t.empty() || t[0] == '#') continue;
    const auto fields = io::split_fields(t);
    if (first) {
      first = false;
      if (!fields.empty() && (fields[0] == "x" || fields[0] == "X")) {
        if (fields.size() != 3 || fields[1] != "y" || fields[2] != "z")
          fail("expected the header 'x,y,z' (or no header), got '" + t + "'");
        continue;
      }
    }
    if (fields.size() != 3) fail("expected 3 fields x,y,z, got " + std::to_string(fields.size()) + " in '" + t + "'");
    SitePoint sp;
    sp.line = line_no;
    static const char* names[] = {"x", "y", "z"};
    for (int k = 0; k < 3; ++k) {
      const std::string& f = fields[static_cast<std::size_t>(k)];
      double v = 0.0;
      const auto r = std::from_chars(f.data(), f.data() + f.size(), v);
      if (f.empty() || r.ec != std::errc() || r.ptr != f.data() + f.size())
        fail(std::string("field ") + names[k] + ": expected a number, got '" + f + "'");
      if (!std::isfinite(v)) fail(std::string("field ") + names[k] + ": expected a finite number, got '" + f + "'");
      sp.p[k] = v;
    }
    out.push_back(sp);
    if (out.size() > kMaxPoints)
      fail("more than " + std::to_string(kMaxPoints) + " samples (thin the survey: the fit needs far fewer)");
  }
  if (out.empty()) throw InputError(source + ": no samples (expected rows x,y,z)");
  return out;
}

std::vector<SitePoint> read_site_csv(const std::string& path) {
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a folder, expected a CSV file of x,y,z rows");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open the points file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return parse_site_csv(ss.str(), path);
}

Vec3 gamma_at(const curve::PlanarFunction& alpha1, const curve::PlanarFunction& phi, const Vec2& c, double scale,
              double theta) {
  const double r = ray_root(alpha1, c, scale, theta);
  const double x = c.x() + r * std::cos(theta), y = c.y() + r * std::sin(theta);
  return {x, y, phi.eval_grad(x, y).value};  // eq. (2) with sigma = 1: z = Phi on alpha2 = 0
}

FitResult fit_curve(const std::vector<SitePoint>& pts, const FitParams& params, const std::string& source) {
  params.validate();
  const std::size_t n = pts.size();
  auto line = [&](std::size_t i) { return std::to_string(pts[i].line); };
  if (n < kMinPoints)
    throw InputError(source + ": " + std::to_string(n) + " sample(s); at least " + std::to_string(kMinPoints) +
                     " are needed to fit a closed curve");
  std::vector<Vec2> p(n);
  for (std::size_t i = 0; i < n; ++i) p[i] = xy(pts[i].p);
  Vec2 lo = p[0], hi = p[0];
  for (const auto& q : p) { lo = lo.cwiseMin(q); hi = hi.cwiseMax(q); }
  const double extent = (hi - lo).norm();
  // Repeated points: one (x, y) cannot carry two samples (the curve's
  // projection on the plane is a simple closed curve: alpha1 depends on x, y only).
  for (std::size_t i = 0; i < n; ++i)
    for (std::size_t j = i + 1; j < n; ++j)
      if ((p[i] - p[j]).norm() <= 1e-9 * (1.0 + extent)) {
        const bool same = (pts[i].p - pts[j].p).norm() <= 1e-9 * (1.0 + extent);
        throw InputError(source + ":" + line(j) + ": the same " + (same ? "point" : "(x, y)") + " as line " + line(i) +
                         (same ? " (duplicate sample)" : " with another z: the curve's projection on the xy plane would cross itself"));
      }
  // Collinear: the samples span no area.
  {
    Vec2 m(0, 0);
    for (const auto& q : p) m += q;
    m /= static_cast<double>(n);
    Eigen::Matrix2d C = Eigen::Matrix2d::Zero();
    for (const auto& q : p) C += (q - m) * (q - m).transpose();
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> es(C);
    if (!(es.eigenvalues()(0) > 1e-12 * es.eigenvalues()(1)))
      throw InputError(source + ": the " + std::to_string(n) + " samples lie on one line (in x, y): they enclose no area");
  }

  FitResult res;
  // ---- order along the curve
  std::vector<std::size_t> order(n);
  std::iota(order.begin(), order.end(), 0);
  if (is_simple(p, order)) {
    res.ordered = true;
    res.order_method = "rows in file order (the polygon through them is simple)";
  } else {
    res.ordered = false;
    order = tour(p);
    std::size_t ea = 0, eb = 0;
    if (!is_simple(p, order, &ea, &eb))
      throw InputError(source + ": cannot order the samples along one closed curve (the shortest tour found crosses "
                       "itself between lines " + line(order[ea]) + " and " + line(order[eb]) + ")");
    res.order_method = "rows not in order: ordered by a nearest-neighbour tour improved by 2-opt";
  }
  if (signed_area(p, order) < 0) std::reverse(order.begin(), order.end());
  // ---- closed? the longest gap against the median spacing
  std::vector<double> edge(n);
  for (std::size_t i = 0; i < n; ++i) edge[i] = (p[order[(i + 1) % n]] - p[order[i]]).norm();
  {
    std::vector<double> sorted = edge;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(n / 2), sorted.end());
    const double med = sorted[n / 2];
    const std::size_t g = static_cast<std::size_t>(std::max_element(edge.begin(), edge.end()) - edge.begin());
    if (edge[g] > params.max_gap * med)
      throw InputError(source + ": the samples do not close: lines " + line(order[g]) + " and " +
                       line(order[(g + 1) % n]) + " are neighbours along the curve but " + fmt(edge[g]) + " m apart, " +
                       fmt(edge[g] / med, 3) + " times the median spacing " + fmt(med) + " m (--max-gap " +
                       fmt(params.max_gap, 3) + "); sample the whole perimeter");
  }
  res.order = order;

  // ---- centre: the kernel of the polygon simplified within the tolerance
  // (noise below it does not count), shrunk to half its inradius
  const std::vector<std::size_t> keep = simplify(p, order, params.tolerance);
  std::vector<EdgeLine> lines;
  for (std::size_t k = 0; k < keep.size(); ++k) {
    const Vec2 a = p[order[keep[k]]], b = p[order[keep[(k + 1) % keep.size()]]];
    const Vec2 d = (b - a).normalized();
    const Vec2 nrm(-d.y(), d.x());
    lines.push_back({nrm, nrm.dot(a), k});
  }
  const Vec2 blo = lo - Vec2(extent, extent), bhi = hi + Vec2(extent, extent);
  auto margin_at = [&](const Vec2& c, std::size_t* worst) {
    double m = std::numeric_limits<double>::infinity();
    for (std::size_t k = 0; k < lines.size(); ++k) {
      const double v = lines[k].n.dot(c) - lines[k].b;
      if (v < m) { m = v; if (worst) *worst = k; }
    }
    return m;
  };
  double tlo = -extent, thi = extent;
  for (int it = 0; it < 80; ++it) {
    const double t = 0.5 * (tlo + thi);
    if (kernel(lines, blo, bhi, t).empty()) thi = t; else tlo = t;
  }
  const double tstar = tlo;
  if (!(tstar > 1e-9 * extent)) {
    const std::vector<Vec2> K = kernel(lines, blo, bhi, tstar);
    const Vec2 c = K.empty() ? Vec2(0.5 * (lo + hi)) : centroid(K);
    std::size_t w = 0;
    const double m = margin_at(c, &w);
    const std::size_t a = order[keep[lines[w].i]], b = order[keep[(lines[w].i + 1) % keep.size()]];
    throw InputError(source + ": the samples are not star-shaped: no centre sees the whole curve (within the tolerance " +
                     fmt(params.tolerance) + " m); from the best centre " + pt2(c) + " the stretch from line " +
                     line(a) + " to line " + line(b) + " is seen from behind by " + fmt(-m) +
                     " m. Split the site or survey a star-shaped perimeter");
  }
  const std::vector<Vec2> Khalf = kernel(lines, blo, bhi, 0.5 * tstar);
  Frame F;
  F.c = centroid(Khalf);
  res.centre = F.c;
  res.kernel_margin = margin_at(F.c, nullptr);

  // ---- samples in the frame of c
  F.L = 0;
  for (const auto& q : p) F.L = std::max(F.L, (q - F.c).norm());
  double zsum = 0, wsum = 0;
  std::vector<Sample> S(n);
  for (std::size_t k = 0; k < n; ++k) {
    const std::size_t i = order[k];
    const double w = 0.5 * (edge[k] + edge[(k + n - 1) % n]);
    S[i].w = w;
    wsum += w;
    zsum += w * pts[i].p.z();
  }
  F.zc = zsum / wsum;
  // Sparse samples (edges longer than 1.5 P/60, P the polygon's length):
  // pseudo-samples on the polygon's edges with a tenth of the weight keep
  // the series from wandering between waypoints (e.g. a site given by its
  // corners). They shape the fit only; the tolerance is on the samples.
  std::vector<Vec3> at_xyz(n);
  for (std::size_t i = 0; i < n; ++i) at_xyz[i] = pts[i].p;
  {
    const double P = std::accumulate(edge.begin(), edge.end(), 0.0), h = P / 60.0;
    for (std::size_t k = 0; k < n; ++k) {
      if (edge[k] <= 1.5 * h) continue;
      const int m = static_cast<int>(std::ceil(edge[k] / h)) - 1;
      const Vec3 a = pts[order[k]].p, b = pts[order[(k + 1) % n]].p;
      for (int j = 1; j <= m; ++j) {
        at_xyz.push_back(a + (b - a) * (static_cast<double>(j) / (m + 1)));
        Sample ps;
        ps.w = 0.1 * edge[k] / (m + 1);
        wsum += ps.w;
        S.push_back(ps);
      }
    }
  }
  const std::size_t nS = S.size();
  F.s_min = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < nS; ++i) {
    const Vec2 u = (xy(at_xyz[i]) - F.c) / F.L;
    S[i].s = u.squaredNorm();
    S[i].r = u.norm();
    S[i].th = std::atan2(u.y(), u.x());
    S[i].w /= wsum;
    S[i].z = (at_xyz[i].z() - F.zc) / F.L;
    F.s_min = std::min(F.s_min, S[i].s);
  }
  res.scale = F.L;
  if (nS > n) res.notes.push_back(std::to_string(nS - n) + " pseudo-samples on long polygon edges (weight 0.1) shape the fit between sparse samples");

  // The roughness penalty acts on W's coefficients; a change dW moves Gamma
  // by about r dW / (2 W) (scaled), so it is taken relative to W's size (the
  // mean of 1/s): a thin site (W large at its narrow sides) is not over-smoothed.
  double wbar = 0;
  for (const auto& sm : S) wbar += sm.w / sm.s;
  const double lambda_w = params.smoothing / (wbar * wbar);

  // ---- the fit for K harmonics
  // More harmonics than samples is allowed: the roughness penalty then picks
  // the smoothest series through sparse waypoints (e.g. only the corners).
  const int k_cap = params.max_harmonics;
  auto build = [&](int K, Model& md, std::string& why) -> bool {
    // 1/r^2 as a Fourier series first: c0 from its minimum.
    Fourier w;
    w.K = K;
    {
      Eigen::MatrixXd A(static_cast<Eigen::Index>(nS), 2 * K + 1);
      Eigen::VectorXd y(static_cast<Eigen::Index>(nS)), sw(static_cast<Eigen::Index>(nS));
      for (std::size_t i = 0; i < nS; ++i) {
        const auto r = static_cast<Eigen::Index>(i);
        A(r, 0) = 1.0;
        for (int k = 1; k <= K; ++k) { A(r, 2 * k - 1) = std::cos(k * S[i].th); A(r, 2 * k) = std::sin(k * S[i].th); }
        y[r] = 1.0 / S[i].s;
        sw[r] = std::sqrt(S[i].w) * S[i].s * S[i].r / 2.0;  // d(1/s) ~ 2 dr / r^3
      }
      w.beta = solve_ls(A, y, sw, K, lambda_w);
    }
    double wmin = std::numeric_limits<double>::infinity();
    for (int j = 0; j < kAngles; ++j) wmin = std::min(wmin, w.even(2 * M_PI * j / kAngles) + w.odd(2 * M_PI * j / kAngles));
    A1 m;
    m.f.K = K;
    m.c0 = 0.5 * std::max(wmin, 0.25);
    const int Ke = K - K % 2, Ko = K % 2 ? K : K - 1;
    int n_min = std::max({Ke - 2, Ko - 3, 2});
    n_min += n_min % 2;
    m.N = n_min;
    bool ok = false;
    for (int it = 0; it < 40; ++it) {
      m.e2 = kGammaA1 * F.s_min / m.N;
      fit_a1(m, S, lambda_w);
      double gap = 0;
      const int N = blend_order(m.f, n_min, &gap);
      if (N == 0 || N < 0) { m.c0 *= 0.5; continue; }  // W - c0 not positive enough: lower c0
      if (N <= m.N) { ok = true; break; }
      m.N = N;
    }
    if (!ok) { why = "could not make alpha1 increase along every ray from the centre (P >= (1 + 1/N)|O|)"; return false; }
    md.a1 = m;
    // kappa: |grad alpha1| ~ 1 /m on Gamma (median over the samples)
    std::vector<double> g(n);
    for (std::size_t i = 0; i < n; ++i) g[i] = m.grad_norm(S[i].s, S[i].th) / F.L;
    std::nth_element(g.begin(), g.begin() + static_cast<std::ptrdiff_t>(n / 2), g.end());
    md.kappa = 1.0 / g[n / 2];
    // Phi: heights at the samples' rays' crossings of the fitted alpha1 = 0
    md.M = Ke;
    md.eh2 = kGammaPhi * F.s_min / std::max(md.M, 1);
    md.ph.K = K;
    {
      Eigen::MatrixXd A(static_cast<Eigen::Index>(nS), 2 * K + 1);
      Eigen::VectorXd y(static_cast<Eigen::Index>(nS)), sw(static_cast<Eigen::Index>(nS));
      for (std::size_t i = 0; i < nS; ++i) {
        // s on Gamma along this ray: a few Newton steps on the scaled F
        double r = S[i].r;
        for (int it = 0; it < 60; ++it) {
          double Fr = 0, Ft = 0;
          m.partials(r * r, S[i].th, Fr, Ft);
          if (!(Fr > 0)) break;
          const double step = -m.value(r * r, S[i].th) / Fr;  // Newton along the ray (F increases along it)
          r += std::clamp(step, -0.5 * r, 0.5 * r);
          if (std::abs(step) < 1e-14) break;
        }
        const double s = r * r, q2 = s / (s + md.eh2), qM = std::pow(q2, 0.5 * md.M), qM1 = qM * std::sqrt(q2);
        const auto row = static_cast<Eigen::Index>(i);
        A(row, 0) = 1.0;
        for (int k = 1; k <= K; ++k) {
          const double f = k % 2 == 0 ? qM : qM1;
          A(row, 2 * k - 1) = f * std::cos(k * S[i].th);
          A(row, 2 * k) = f * std::sin(k * S[i].th);
        }
        y[row] = S[i].z;
        sw[row] = std::sqrt(S[i].w);
      }
      md.ph.beta = solve_ls(A, y, sw, K, params.smoothing);
    }
    md.alpha1 = a1_text(m, F, md.kappa);
    md.phi = phi_text(md.ph, md.M, md.eh2, F);
    try {
      (void)curve::Expression::compile(md.alpha1);
      (void)curve::Expression::compile(md.phi);
    } catch (const curve::ExpressionError& e) {
      why = std::string("the expression for K = ") + std::to_string(K) + " is too large: " + e.what();
      return false;
    }
    return true;
  };

  // Approximate distance of every sample for a model (first order: F/|grad F|
  // across, the height error along z), to choose K cheaply.
  auto approx_max = [&](const Model& md) {
    double worst = 0;
    for (std::size_t i = 0; i < n; ++i) {
      const double dr = md.a1.value(S[i].s, S[i].th) / md.a1.grad_norm(S[i].s, S[i].th) * F.L;
      const double s = S[i].s, q2 = s / (s + md.eh2), qM = std::pow(q2, 0.5 * md.M), qM1 = qM * std::sqrt(q2);
      double h = md.ph.beta[0];
      for (int k = 1; k <= md.ph.K; ++k)
        h += (k % 2 == 0 ? qM : qM1) * (md.ph.beta[2 * k - 1] * std::cos(k * S[i].th) + md.ph.beta[2 * k] * std::sin(k * S[i].th));
      const double dz = (h - S[i].z) * F.L;
      worst = std::max(worst, std::hypot(dr, dz));
    }
    return worst;
  };

  const int k_lo = params.harmonics > 0 ? params.harmonics : 1;
  const int k_hi = params.harmonics > 0 ? params.harmonics : std::min(params.max_harmonics, k_cap);
  Model best;
  bool have = false;
  double best_max = std::numeric_limits<double>::infinity();
  Distances bestD;
  std::string why_stop;
  for (int K = k_lo; K <= k_hi; ++K) {
    Model md;
    std::string why;
    if (!build(K, md, why)) { why_stop = why; if (have) break; continue; }
    if (params.harmonics == 0 && K < k_hi && approx_max(md) > 0.9 * params.tolerance) continue;
    const auto a1 = curve::make_expression_function(md.alpha1);
    const auto ph = curve::make_expression_function(md.phi);
    Distances D = distances(*a1, *ph, F, pts);
    const double mx = *std::max_element(D.d.begin(), D.d.end());
    if (mx < best_max) { best_max = mx; best = md; bestD = std::move(D); have = true; }
    if (mx <= params.tolerance) break;
  }
  if (!have) throw InputError(source + ": no curve could be built: " + why_stop);
  res.alpha1 = best.alpha1;
  res.phi = best.phi;
  res.kappa = best.kappa;
  res.c0 = best.a1.c0;
  res.eps2 = best.a1.e2;
  res.harmonics = best.a1.f.K;
  res.blend_order = best.a1.N;
  res.distance = bestD.d;
  res.nearest = bestD.nearest;
  res.gamma = bestD.loop;
  res.max_distance = best_max;
  double ss = 0;
  for (std::size_t i = 0; i < n; ++i) {
    ss += bestD.d[i] * bestD.d[i];
    if (bestD.d[i] > bestD.d[res.worst]) res.worst = i;
  }
  res.rms_distance = std::sqrt(ss / static_cast<double>(n));
  res.within_tolerance = best_max <= params.tolerance;
  for (std::size_t j = 0; j < res.gamma.size(); ++j) res.length += (res.gamma[(j + 1) % res.gamma.size()] - res.gamma[j]).norm();
  if (params.harmonics == 0)
    res.notes.push_back("K = " + std::to_string(res.harmonics) + ": the fewest harmonics that bring every sample within " +
                        fmt(params.tolerance) + " m" + (res.within_tolerance ? "" : " (none did, up to K = " + std::to_string(k_hi) + ")"));
  if (!why_stop.empty()) res.notes.push_back("a K was skipped: " + why_stop);
  return res;
}

FitTeam make_fit_team(const FitResult& fit, const FitTeamParams& tp, const std::string& source) {
  FitTeam T;
  const double d1 = 2.0 * tp.augmented_radius + tp.epsilon;
  T.arc_bound = static_cast<int>(std::floor(fit.length / d1));
  T.chord_bound = chord_packing(fit.gamma, d1);
  int n = tp.robots;
  const bool fixed = n > 0;
  if (!fixed) n = std::clamp(static_cast<int>(std::floor(0.6 * T.arc_bound)), 1, std::max(1, T.chord_bound - 1));
  if (fixed && n > T.arc_bound)
    throw InputError(source + ": --robots " + std::to_string(n) + ": at most floor(L / (2 r~ + eps)) = " +
                     std::to_string(T.arc_bound) + " robots fit on Gamma (L = " + fmt(fit.length) + " m)");
  // The start curve: Gamma pushed out along the rays from c by `offset`, 0.5 m above.
  std::vector<Vec3> loop;
  std::vector<double> arc{0.0};
  for (const auto& g : fit.gamma) {
    const Vec2 d = (xy(g) - fit.centre).normalized();
    const Vec2 q = xy(g) + tp.offset * d;
    loop.emplace_back(q.x(), q.y(), g.z() + 0.5);
  }
  for (std::size_t j = 1; j <= loop.size(); ++j) arc.push_back(arc.back() + (loop[j % loop.size()] - loop[j - 1]).norm());
  const double total = arc.back();
  for (; n >= 1; --n) {
    std::vector<Vec3> s;
    std::size_t j = 0;
    for (int k = 0; k < n; ++k) {
      const double target = total * k / n;
      while (j + 1 < arc.size() && arc[j + 1] < target) ++j;
      const double f = (target - arc[j]) / std::max(arc[j + 1] - arc[j], 1e-300);
      s.push_back(loop[j] + f * (loop[(j + 1) % loop.size()] - loop[j]));
    }
    double dmin = std::numeric_limits<double>::infinity();
    for (std::size_t a = 0; a < s.size(); ++a)
      for (std::size_t b = a + 1; b < s.size(); ++b) dmin = std::min(dmin, (s[a] - s[b]).norm());
    if (dmin > 1.05 * d1) { T.starts = s; break; }
    if (fixed)
      throw InputError(source + ": --robots " + std::to_string(n) + ": evenly spaced starts " + fmt(tp.offset) +
                       " m outside Gamma come within " + fmt(dmin) + " m of each other (Assumption 1 (i) needs > 2 r~ + eps = " +
                       fmt(d1) + " m)");
  }
  if (T.starts.empty()) throw InputError(source + ": the curve is too short for a team (L = " + fmt(fit.length) + " m)");
  T.note = std::to_string(T.starts.size()) + " robot(s) " + fmt(tp.offset) +
           " m outside Gamma along the rays from the centre and 0.5 m above it, evenly spaced";
  // Travel: reach Gamma at a fraction of v_max (the tangential term shares
  // the speed), then settle (the example sites converge within 25 s from a
  // 1 m offset); at least 60 s.
  T.duration = tp.duration > 0 ? tp.duration : std::max(60.0, std::ceil(4.0 * (tp.offset + 0.5) / 0.2 + 30.0));
  return T;
}

std::string fit_scenario_yaml(const FitResult& fit, const FitTeamParams& tp, const FitTeam& team, const std::string& name,
                              const std::string& points_source) {
  std::string quoted;  // a YAML double-quoted scalar
  for (const char ch : name) {
    if (ch == '"' || ch == '\\') quoted += '\\';
    if (static_cast<unsigned char>(ch) >= 0x20) quoted += ch;
  }
  std::ostringstream o;
  o << "# Fitted by `perimeter fit " << points_source << "` (docs/curve_tools.md).\n"
    << "# " << fit.order_method << "; centre (" << num(fit.centre.x()) << ", " << num(fit.centre.y()) << "), scale "
    << num(fit.scale) << " m,\n"
    << "# K = " << fit.harmonics << " harmonics, blend order N = " << fit.blend_order << ", c0 = " << num(fit.c0) << ".\n"
    << "# Distance of the samples to Gamma: max " << fmt(fit.max_distance) << " m, RMS " << fmt(fit.rms_distance)
    << " m; length of Gamma " << fmt(fit.length) << " m.\n"
    << "# alpha1 = kappa (s W - 1), W = c0 + q^N P + q^(N+1) O > 0, increasing along every ray from the centre:\n"
    << "# its only critical point is the centre, a minimum (Assumption 2). alpha2 = z - phi (eq. 2).\n"
    << "name: \"" << quoted << "\"\n"
    << "curve:\n"
    << "  alpha1: \"" << fit.alpha1 << "\"\n"
    << "  phi: \"" << fit.phi << "\"\n"
    << "  sigma: 1\n"
    << "team:\n"
    << "  augmented_radius: " << num(tp.augmented_radius) << "\n"
    << "  epsilon: " << num(tp.epsilon) << "\n"
    << "  defaults: {radius: " << num(tp.radius) << ", sensing_radius: " << num(tp.sensing_radius) << "}\n"
    << "  # " << team.note << " (arc bound " << team.arc_bound << ", chord packing " << team.chord_bound << ")\n"
    << "  robots:\n";
  for (std::size_t i = 0; i < team.starts.size(); ++i) {
    const Vec3& s = team.starts[i];
    o << "    - {id: " << i << ", position: [" << fmt(s.x(), 10) << ", " << fmt(s.y(), 10) << ", " << fmt(s.z(), 10)
      << "]}\n";
  }
  o << "control:\n  v_max: 0.2\n  saturation: clip\n"
    << "simulation:\n  model: kinematic\n  dt: 0.02\n  duration: " << num(team.duration) << "\n  seed: 1\n";
  return o.str();
}

}  // namespace perimeter::analysis
