// SPDX-License-Identifier: MIT
// The tape interpreter: one pass over the tape on dual numbers (dual.hpp),
// or the polynomial fast path, for Expression::value, eval_grad and
// eval_hessian (one template for all three: they agree bit for bit).
#include "perimeter/curve/expression_internal.hpp"

#include <algorithm>
#include <cmath>

namespace perimeter::curve {

using namespace detail;

// Polynomial fast path: powers of x and y once, then one pass over the terms.
template <int K>
inline Jet<K> ExpressionCompiler::run_poly(const Expression& e, double x, double y) noexcept {
  double xp[kMaxPolyDegree + 1];
  double yp[kMaxPolyDegree + 1];
  xp[0] = 1.0;
  yp[0] = 1.0;
  for (int k = 1; k <= e.poly_deg_x_; ++k) xp[k] = xp[k - 1] * x;
  for (int k = 1; k <= e.poly_deg_y_; ++k) yp[k] = yp[k - 1] * y;
  Jet<K> r = constant<K>(0.0);
  for (const Expression::PolyTerm& t : e.poly_) {
    const double xi = xp[t.i], yj = yp[t.j];
    r.v += t.c * xi * yj;
    if constexpr (K >= 1) {
      r.dx += t.ci * xp[t.i1] * yj;
      r.dy += t.cj * xi * yp[t.j1];
    }
    if constexpr (K == 2) {
      r.xx += t.cii * xp[t.i2] * yj;
      r.xy += t.cij * xp[t.i1] * yp[t.j1];
      r.yy += t.cjj * xi * yp[t.j2];
    }
  }
  return r;
}

// The interpreter: one pass over the tape, results in SSA slots on the stack.
template <int K>
Jet<K> ExpressionCompiler::run(const Expression& e, double x, double y) noexcept {
  Jet<K> s[Expression::max_slots];  // uninitialised on purpose: each slot is written before read
  s[0] = variable<K>(x, 0);
  s[1] = variable<K>(y, 1);
  const Instr* tape = e.tape_.data();
  const std::size_t size = e.tape_.size();
  for (std::size_t i = 0; i < size; ++i) {
    const Instr& in = tape[i];
    const Jet<K>& a = s[in.a];
    const double c = in.c;
    Jet<K>& r = s[i + 2];
    switch (static_cast<Op>(in.op)) {
      case Op::konst: r = constant<K>(c); break;
      case Op::add: r = map2(a, s[in.b], [](double p, double q) { return p + q; }); break;
      case Op::sub: r = map2(a, s[in.b], [](double p, double q) { return p - q; }); break;
      case Op::mul: r = mul(a, s[in.b]); break;
      case Op::div: r = div(a, s[in.b]); break;
      case Op::neg: r = map1(a, [](double p) { return -p; }); break;
      case Op::add_c: r = a; r.v = a.v + c; break;
      case Op::mul_c: r = map1(a, [c](double p) { return c * p; }); break;
      case Op::mul_add:
        r = map2(a, s[in.b], [c](double p, double q) { return p + c * q; });
        break;
      case Op::rsub_c: r = map1(a, [](double p) { return -p; }); r.v = c - a.v; break;
      case Op::div_c: r = map1(a, [c](double p) { return p / c; }); break;
      case Op::rdiv_c: {
        // f = c/a: f' = -f/a, f'' = 2f/a^2.
        const double f = c / a.v;
        const double f1 = K >= 1 ? -f / a.v : 0.0;
        r = chain1(a, f, f1, K == 2 ? -2.0 * f1 / a.v : 0.0);
        break;
      }
      case Op::sq: r = chain1(a, c * (a.v * a.v), K >= 1 ? 2.0 * c * a.v : 0.0, 2.0 * c); break;
      case Op::powi: {
        // f = c a^n: f' = c n a^(n-1), f'' = c n (n-1) a^(n-2); no log, so
        // negative bases are fine.
        const int n = in.n;
        const double f = c * ipow(a.v, n);
        const double f1 = K >= 1 ? c * n * ipow(a.v, n - 1) : 0.0;
        const double f2 = K == 2 ? c * (n * (n - 1)) * ipow(a.v, n - 2) : 0.0;
        r = chain1(a, f, f1, f2);
        break;
      }
      case Op::pow_c: {
        // Constant exponent: the b' log(a) term vanishes (no NaN for a < 0
        // from it).
        const double f = std::pow(a.v, c);
        const double f1 = K >= 1 ? c * std::pow(a.v, c - 1.0) : 0.0;
        const double f2 = K == 2 ? c * (c - 1.0) * std::pow(a.v, c - 2.0) : 0.0;
        r = chain1(a, f, f1, f2);
        break;
      }
      case Op::pow_base: {
        // f = c^a: f' = f log c, f'' = f log^2 c.
        const double f = std::pow(c, a.v);
        const double lc = K >= 1 ? std::log(c) : 0.0;
        r = chain1(a, f, f * lc, f * lc * lc);
        break;
      }
      case Op::pow: {
        const Jet<K>& b = s[in.b];
        Partials2 p{std::pow(a.v, b.v), 0, 0, 0, 0, 0};
        if constexpr (K >= 1) {
          // d/da = b a^(b-1), d/db = a^b log a.
          const double pb1 = std::pow(a.v, b.v - 1.0);
          const double la = std::log(a.v);
          p.fa = b.v * pb1;
          p.fb = p.f * la;
          if constexpr (K == 2) {
            p.faa = b.v * (b.v - 1.0) * std::pow(a.v, b.v - 2.0);
            p.fab = pb1 * (1.0 + b.v * la);
            p.fbb = p.fb * la;
          }
        }
        r = chain2(a, b, p);
        break;
      }
      case Op::sin: {
        const double sn = std::sin(a.v);
        if constexpr (K == 0) {
          r = {sn};
        } else {
          r = chain1(a, sn, std::cos(a.v), -sn);
        }
        break;
      }
      case Op::cos: {
        const double cs = std::cos(a.v);
        if constexpr (K == 0) {
          r = {cs};
        } else {
          r = chain1(a, cs, -std::sin(a.v), -cs);
        }
        break;
      }
      case Op::tan: {
        // tan' = 1 + tan^2, tan'' = 2 tan (1 + tan^2).
        const double t = std::tan(a.v);
        const double f1 = 1.0 + t * t;
        r = chain1(a, t, f1, 2.0 * t * f1);
        break;
      }
      case Op::exp: {
        const double ex = std::exp(a.v);
        r = chain1(a, ex, ex, ex);
        break;
      }
      case Op::log: {
        // log' = 1/a, log'' = -1/a^2.
        const double inv = K >= 1 ? 1.0 / a.v : 0.0;
        r = chain1(a, std::log(a.v), inv, -inv * inv);
        break;
      }
      case Op::sqrt: {
        // sqrt' = 1/(2 sqrt a), sqrt'' = -1/(4 a sqrt a).
        const double sq = std::sqrt(a.v);
        r = chain1(a, sq, K >= 1 ? 0.5 / sq : 0.0, K == 2 ? -0.25 / (sq * a.v) : 0.0);
        break;
      }
      case Op::tanh: {
        // tanh' = 1 - tanh^2, tanh'' = -2 tanh (1 - tanh^2).
        const double t = std::tanh(a.v);
        const double f1 = 1.0 - t * t;
        r = chain1(a, t, f1, -2.0 * t * f1);
        break;
      }
      case Op::atan2: {
        // f = atan2(u, v), q = u^2 + v^2: f_u = v/q, f_v = -u/q,
        // f_uu = -2uv/q^2, f_uv = (u^2 - v^2)/q^2, f_vv = 2uv/q^2.
        const Jet<K>& b = s[in.b];
        Partials2 p{std::atan2(a.v, b.v), 0, 0, 0, 0, 0};
        if constexpr (K >= 1) {
          const double u = a.v, v = b.v;
          const double q = u * u + v * v;
          p.fa = v / q;
          p.fb = -u / q;
          if constexpr (K == 2) {
            const double q2 = q * q;
            p.faa = -2.0 * u * v / q2;
            p.fab = (u * u - v * v) / q2;
            p.fbb = 2.0 * u * v / q2;
          }
        }
        r = chain2(a, b, p);
        break;
      }
    }
  }
  return s[e.result_];
}


double Expression::value(double x, double y) const noexcept {
  return ExpressionCompiler::eval<0>(*this, x, y).v;
}

PlanarGrad Expression::eval_grad(double x, double y) const noexcept {
  const Jet<1> j = ExpressionCompiler::eval<1>(*this, x, y);
  return {j.v, j.dx, j.dy};
}

// eval_grad at n points. The polynomial fast path runs term by term over
// blocks of points (loops the compiler vectorises), each point's sums in
// run_poly's order: the same bits as eval_grad. The tape runs point by point.
void Expression::eval_grad_batch(std::size_t n, const double* x, const double* y, double* value, double* dx,
                                 double* dy) const noexcept {
  if (poly_.empty()) {
    for (std::size_t k = 0; k < n; ++k) {
      const PlanarGrad g = eval_grad(x[k], y[k]);
      value[k] = g.value;
      dx[k] = g.dx;
      dy[k] = g.dy;
    }
    return;
  }
  constexpr std::size_t kBlock = 32;
  constexpr int kDeg = ExpressionCompiler::kMaxPolyDegree;
  double xp[kDeg + 1][kBlock], yp[kDeg + 1][kBlock];
  for (std::size_t b = 0; b < n; b += kBlock) {
    const std::size_t m = std::min(kBlock, n - b);
    double* __restrict rv = value + b;
    double* __restrict rx = dx + b;
    double* __restrict ry = dy + b;
    for (std::size_t k = 0; k < m; ++k) {
      xp[0][k] = 1.0;
      yp[0][k] = 1.0;
      rv[k] = 0.0;
      rx[k] = 0.0;
      ry[k] = 0.0;
    }
    for (int d = 1; d <= poly_deg_x_; ++d) {
      for (std::size_t k = 0; k < m; ++k) xp[d][k] = xp[d - 1][k] * x[b + k];
    }
    for (int d = 1; d <= poly_deg_y_; ++d) {
      for (std::size_t k = 0; k < m; ++k) yp[d][k] = yp[d - 1][k] * y[b + k];
    }
    for (const PolyTerm& t : poly_) {
      const double* __restrict xi = xp[t.i];
      const double* __restrict yj = yp[t.j];
      const double* __restrict xi1 = xp[t.i1];
      const double* __restrict yj1 = yp[t.j1];
      for (std::size_t k = 0; k < m; ++k) {
        rv[k] += t.c * xi[k] * yj[k];
        rx[k] += t.ci * xi1[k] * yj[k];
        ry[k] += t.cj * xi[k] * yj1[k];
      }
    }
  }
}

PlanarHessian Expression::eval_hessian(double x, double y) const noexcept {
  const Jet<2> j = ExpressionCompiler::eval<2>(*this, x, y);
  return {j.v, j.dx, j.dy, j.xx, j.xy, j.yy};
}

}  // namespace perimeter::curve
