// SPDX-License-Identifier: MIT
// Forward-mode dual numbers ("jets") in (x, y), the arithmetic of the
// expression tape: value, gradient (K >= 1) and Hessian (K == 2), and the
// integer powers shared by the interpreter and constant folding. Private to
// perimeter_curve (expression_*.cpp).
#pragma once

namespace perimeter::curve::detail {

// Jets: value, gradient (K >= 1) and Hessian (K == 2) with respect to (x, y).
// One interpreter template serves value(), eval_grad() and eval_hessian(); the
// value is computed by the same code in all three, so they agree bit for bit.

template <int K>
struct Jet;
template <>
struct Jet<0> {
  double v;
};
template <>
struct Jet<1> {
  double v, dx, dy;
};
template <>
struct Jet<2> {
  double v, dx, dy, xx, xy, yy;
};

template <int K>
Jet<K> variable(double value, int which) noexcept {
  if constexpr (K == 0) {
    return {value};
  } else if constexpr (K == 1) {
    return {value, which == 0 ? 1.0 : 0.0, which == 0 ? 0.0 : 1.0};
  } else {
    return {value, which == 0 ? 1.0 : 0.0, which == 0 ? 0.0 : 1.0, 0.0, 0.0, 0.0};
  }
}

template <int K>
Jet<K> constant(double c) noexcept {
  if constexpr (K == 0) {
    return {c};
  } else if constexpr (K == 1) {
    return {c, 0.0, 0.0};
  } else {
    return {c, 0.0, 0.0, 0.0, 0.0, 0.0};
  }
}

// Applies a linear map f field by field (add, sub, neg, scale).
template <int K, class F>
Jet<K> map1(const Jet<K>& a, F f) noexcept {
  if constexpr (K == 0) {
    return {f(a.v)};
  } else if constexpr (K == 1) {
    return {f(a.v), f(a.dx), f(a.dy)};
  } else {
    return {f(a.v), f(a.dx), f(a.dy), f(a.xx), f(a.xy), f(a.yy)};
  }
}

template <int K, class F>
Jet<K> map2(const Jet<K>& a, const Jet<K>& b, F f) noexcept {
  if constexpr (K == 0) {
    return {f(a.v, b.v)};
  } else if constexpr (K == 1) {
    return {f(a.v, b.v), f(a.dx, b.dx), f(a.dy, b.dy)};
  } else {
    return {f(a.v, b.v),   f(a.dx, b.dx), f(a.dy, b.dy),
            f(a.xx, b.xx), f(a.xy, b.xy), f(a.yy, b.yy)};
  }
}

// r = f(a) given f, f' and f'' at a.v (chain rule; f2 unused below K == 2).
template <int K>
Jet<K> chain1(const Jet<K>& a, double f0, double f1, double f2) noexcept {
  if constexpr (K == 0) {
    (void)f1;
    (void)f2;
    return {f0};
  } else if constexpr (K == 1) {
    (void)f2;
    return {f0, f1 * a.dx, f1 * a.dy};
  } else {
    return {f0,
            f1 * a.dx,
            f1 * a.dy,
            f1 * a.xx + f2 * (a.dx * a.dx),
            f1 * a.xy + f2 * (a.dx * a.dy),
            f1 * a.yy + f2 * (a.dy * a.dy)};
  }
}

// r = f(a, b) given the partials of f at (a.v, b.v).
struct Partials2 {
  double f, fa, fb, faa, fab, fbb;
};

template <int K>
Jet<K> chain2(const Jet<K>& a, const Jet<K>& b, const Partials2& p) noexcept {
  if constexpr (K == 0) {
    return {p.f};
  } else if constexpr (K == 1) {
    return {p.f, p.fa * a.dx + p.fb * b.dx, p.fa * a.dy + p.fb * b.dy};
  } else {
    const auto h = [&](double ah, double bh, double ai, double aj, double bi, double bj) {
      return p.fa * ah + p.fb * bh + p.faa * (ai * aj) + p.fab * (ai * bj + aj * bi) +
             p.fbb * (bi * bj);
    };
    return {p.f,
            p.fa * a.dx + p.fb * b.dx,
            p.fa * a.dy + p.fb * b.dy,
            h(a.xx, b.xx, a.dx, a.dx, b.dx, b.dx),
            h(a.xy, b.xy, a.dx, a.dy, b.dx, b.dy),
            h(a.yy, b.yy, a.dy, a.dy, b.dy, b.dy)};
  }
}

template <int K>
Jet<K> mul(const Jet<K>& a, const Jet<K>& b) noexcept {
  if constexpr (K == 0) {
    return {a.v * b.v};
  } else if constexpr (K == 1) {
    return {a.v * b.v, a.dx * b.v + a.v * b.dx, a.dy * b.v + a.v * b.dy};
  } else {
    return {a.v * b.v,
            a.dx * b.v + a.v * b.dx,
            a.dy * b.v + a.v * b.dy,
            a.xx * b.v + 2.0 * (a.dx * b.dx) + a.v * b.xx,
            a.xy * b.v + (a.dx * b.dy + a.dy * b.dx) + a.v * b.xy,
            a.yy * b.v + 2.0 * (a.dy * b.dy) + a.v * b.yy};
  }
}

// r = a / b: from a = r b, r' = (a' - r b') / b and
// r'' = (a'' - r' b'^T - b' r'^T - r b'') / b.
template <int K>
Jet<K> div(const Jet<K>& a, const Jet<K>& b) noexcept {
  const double r = a.v / b.v;
  if constexpr (K == 0) {
    return {r};
  } else {
    const double inv = 1.0 / b.v;
    const double gx = (a.dx - r * b.dx) * inv;
    const double gy = (a.dy - r * b.dy) * inv;
    if constexpr (K == 1) {
      return {r, gx, gy};
    } else {
      return {r,
              gx,
              gy,
              (a.xx - 2.0 * (gx * b.dx) - r * b.xx) * inv,
              (a.xy - (gx * b.dy + gy * b.dx) - r * b.xy) * inv,
              (a.yy - 2.0 * (gy * b.dy) - r * b.yy) * inv};
    }
  }
}

// a^m for m >= 0 by binary exponentiation (exact sequence of products, the
// same in every evaluation path and in constant folding).
inline double ipow_nonneg(double a, int m) noexcept {
  double r = 1.0;
  double base = a;
  for (;;) {
    if (m & 1) r *= base;
    m >>= 1;
    if (m == 0) return r;
    base *= base;
  }
}

inline double ipow(double a, int n) noexcept {
  return n >= 0 ? ipow_nonneg(a, n) : 1.0 / ipow_nonneg(a, -n);
}

}  // namespace perimeter::curve::detail
