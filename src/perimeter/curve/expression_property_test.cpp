// SPDX-License-Identifier: MIT
// Property tests of curve::Expression: randomly generated expression trees
// (printed, compiled, evaluated) against an independent recursive evaluator
// for values and finite differences for the exact derivatives, on the tape
// and on the polynomial fast path.
#include "perimeter/curve/expression.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <memory>
#include <numbers>
#include <random>
#include <string>
#include <vector>

// g++ 12 warns falsely (-Wrestrict, GCC bug 105329) on "literal" + std::string
// in the printer below once it is inlined into print().
#pragma GCC diagnostic ignored "-Wrestrict"

namespace perimeter::curve {
namespace {

constexpr double kPi = std::numbers::pi;

// Randomly generated expression trees, with an independent recursive
// evaluator as the oracle for values and finite differences for derivatives.

struct Tree {
  enum Op { X, Y, Pi, C, Neg, Add, Sub, Mul, Div, Pow, PowFn, Sin, Cos, Tan, Exp, Log, Sqrt, Tanh, Atan2 };
  Op op = C;
  double c = 0.0;
  std::shared_ptr<const Tree> a, b;
};
using TreeP = std::shared_ptr<const Tree>;

TreeP node(Tree::Op op, TreeP a = nullptr, TreeP b = nullptr) {
  auto t = std::make_shared<Tree>();
  t->op = op;
  t->a = std::move(a);
  t->b = std::move(b);
  return t;
}
TreeP num(double c) {
  auto t = std::make_shared<Tree>();
  t->op = Tree::C;
  t->c = c;
  return t;
}
// 1 + u^2 > 0: keeps log, sqrt, fractional powers and divisions well defined.
TreeP one_plus_sq(TreeP u) { return node(Tree::Add, num(1), node(Tree::Pow, std::move(u), num(2))); }

// Straightforward recursive evaluation; `scale` collects the largest
// magnitude of any intermediate (for tolerances).
double oracle(const Tree& t, double x, double y, double& scale) {
  const auto ev = [&](const TreeP& p) { return oracle(*p, x, y, scale); };
  double r = 0.0;
  switch (t.op) {
    case Tree::X: r = x; break;
    case Tree::Y: r = y; break;
    case Tree::Pi: r = kPi; break;
    case Tree::C: r = t.c; break;
    case Tree::Neg: r = -ev(t.a); break;
    case Tree::Add: r = ev(t.a) + ev(t.b); break;
    case Tree::Sub: r = ev(t.a) - ev(t.b); break;
    case Tree::Mul: r = ev(t.a) * ev(t.b); break;
    case Tree::Div: r = ev(t.a) / ev(t.b); break;
    case Tree::Pow:
    case Tree::PowFn: {
      const double base = ev(t.a);
      r = std::pow(base, ev(t.b));
      break;
    }
    case Tree::Sin: r = std::sin(ev(t.a)); break;
    case Tree::Cos: r = std::cos(ev(t.a)); break;
    case Tree::Tan: r = std::tan(ev(t.a)); break;
    case Tree::Exp: r = std::exp(ev(t.a)); break;
    case Tree::Log: r = std::log(ev(t.a)); break;
    case Tree::Sqrt: r = std::sqrt(ev(t.a)); break;
    case Tree::Tanh: r = std::tanh(ev(t.a)); break;
    case Tree::Atan2: {
      const double u = ev(t.a);
      r = std::atan2(u, ev(t.b));
      break;
    }
  }
  scale = std::max(scale, std::fabs(r));
  return r;
}

// Precedence level of the printed form: 1 + -, 2 * /, 3 unary minus,
// 4 ^, 5 atoms (numbers, names, calls, parentheses).
int precedence(const Tree& t) {
  switch (t.op) {
    case Tree::C: return t.c < 0 || std::signbit(t.c) ? 3 : 5;  // "-0.5" parses as -(0.5)
    case Tree::Add: case Tree::Sub: return 1;
    case Tree::Mul: case Tree::Div: return 2;
    case Tree::Neg: return 3;
    case Tree::Pow: return 4;
    default: return 5;
  }
}

class Printer {
 public:
  Printer(std::mt19937_64& rng, bool minimal) : rng_(rng), minimal_(minimal) {}

  std::string print(const Tree& t) {
    switch (t.op) {
      case Tree::X: return "x";
      case Tree::Y: return "y";
      case Tree::Pi: return "pi";
      case Tree::C: {
        char buf[40];
        std::snprintf(buf, sizeof buf, "%.17g", t.c);
        return buf;
      }
      case Tree::Neg: return "-" + sp() + child(*t.a, 3);
      case Tree::Add: return child(*t.a, 1) + sp() + "+" + sp() + child(*t.b, 2);
      case Tree::Sub: return child(*t.a, 1) + sp() + "-" + sp() + child(*t.b, 2);
      case Tree::Mul: return child(*t.a, 2) + sp() + "*" + sp() + child(*t.b, 3);
      case Tree::Div: return child(*t.a, 2) + sp() + "/" + sp() + child(*t.b, 3);
      case Tree::Pow: return child(*t.a, 5) + sp() + "^" + sp() + child(*t.b, 3);  // right-assoc
      case Tree::PowFn: return call("pow", t);
      case Tree::Sin: return call("sin", t);
      case Tree::Cos: return call("cos", t);
      case Tree::Tan: return call("tan", t);
      case Tree::Exp: return call("exp", t);
      case Tree::Log: return call("log", t);
      case Tree::Sqrt: return call("sqrt", t);
      case Tree::Tanh: return call("tanh", t);
      case Tree::Atan2: return call("atan2", t);
    }
    return "";
  }

 private:
  // Parenthesised when the child binds looser than `needed` (or always, in
  // the fully parenthesised form).
  std::string child(const Tree& t, int needed) {
    const std::string s = print(t);
    if (minimal_ ? precedence(t) >= needed : precedence(t) == 5) return s;
    return "(" + sp() + s + sp() + ")";
  }
  std::string call(const char* name, const Tree& t) {
    std::string s = std::string(name) + sp() + "(" + sp() + print(*t.a);
    if (t.b) s += sp() + "," + sp() + print(*t.b);
    return s + sp() + ")";
  }
  std::string sp() {
    const auto r = rng_() % 8;
    return r == 0 ? " " : r == 1 ? "  " : r == 2 ? "\t" : "";
  }

  std::mt19937_64& rng_;
  bool minimal_;
};

class Generator {
 public:
  explicit Generator(std::uint64_t seed) : rng_(seed) {}

  // poly_only: + - * unary minus, integer powers and division by constants.
  TreeP generate(int depth, bool poly_only) {
    if (depth == 0 || uniform() < 0.2) return leaf();
    const auto sub = [&] { return generate(depth - 1, poly_only); };
    if (poly_only) {
      switch (rng_() % 7) {
        case 0: return node(Tree::Add, sub(), sub());
        case 1: return node(Tree::Sub, sub(), sub());
        case 2: case 3: return node(Tree::Mul, sub(), sub());
        case 4: return node(Tree::Neg, sub());
        case 5: return node(Tree::Div, sub(), num(pick({2.0, -4.0, 0.3, 7.0})));
        default: return node(Tree::Pow, sub(), num(pick({0.0, 1.0, 2.0, 3.0, 4.0})));
      }
    }
    switch (rng_() % 22) {
      case 0: return node(Tree::Add, sub(), sub());
      case 1: return node(Tree::Sub, sub(), sub());
      case 2: return node(Tree::Mul, sub(), sub());
      case 3: return node(Tree::Div, sub(), one_plus_sq(sub()));
      case 4: return node(Tree::Div, sub(), num(pick({2.0, -0.3, 3.0})));
      case 5: return node(Tree::Div, num(pick({1.0, -2.5})), one_plus_sq(sub()));
      case 6: return node(Tree::Neg, sub());
      case 7: return node(Tree::Pow, sub(), num(pick({2.0, 3.0, 4.0, 5.0})));
      case 8:  // negative integer power of a positive base, printed as ^-n
        return node(Tree::Pow, one_plus_sq(sub()), node(Tree::Neg, num(pick({1.0, 2.0, 3.0}))));
      case 9: return node(Tree::Pow, one_plus_sq(sub()), num(pick({0.5, 1.5, -0.7, 2.25})));
      case 10: return node(Tree::PowFn, one_plus_sq(sub()), node(Tree::Tanh, sub()));
      case 11: return node(Tree::Pow, num(pick({2.0, 0.5, 3.7})), node(Tree::Sin, sub()));
      case 12: return node(Tree::PowFn, sub(), num(3));  // negative bases allowed
      case 13: return node(Tree::Sin, sub());
      case 14: return node(Tree::Cos, sub());
      case 15: return node(Tree::Tan, node(Tree::Tanh, sub()));  // |arg| < 1 < pi/2
      case 16: return node(Tree::Exp, sub());
      case 17: return node(Tree::Log, one_plus_sq(sub()));
      case 18: return node(Tree::Sqrt, rng_() % 2 ? one_plus_sq(sub()) : node(Tree::Exp, sub()));
      case 19: return node(Tree::Tanh, sub());
      case 20: return node(Tree::Atan2, sub(), one_plus_sq(sub()));
      default: return node(Tree::Atan2, one_plus_sq(sub()), sub());
    }
  }

  std::mt19937_64& rng() { return rng_; }
  double uniform() { return std::uniform_real_distribution<double>(0.0, 1.0)(rng_); }

 private:
  TreeP leaf() {
    const double r = uniform();
    if (r < 0.38) return node(Tree::X);
    if (r < 0.76) return node(Tree::Y);
    if (r < 0.80) return node(Tree::Pi);
    if (r < 0.90) return num(pick({0.5, 2.0, -1.0, 3.0, 0.25}));
    return num(std::uniform_real_distribution<double>(-2.0, 2.0)(rng_));  // printed %.17g
  }
  double pick(std::initializer_list<double> values) {
    return *(values.begin() + rng_() % values.size());
  }

  std::mt19937_64 rng_;
};

// Fourth-order central difference of f at t.
double fd(const std::function<double(double)>& f, double t, double h) {
  return (-f(t + 2 * h) + 8 * f(t + h) - 8 * f(t - h) + f(t - 2 * h)) / (12 * h);
}

struct PropertyStats {
  int trees = 0;
  int points = 0;
  int polynomial = 0;
  int skipped = 0;
};

void check_tree(const Tree& tree, Generator& gen, PropertyStats& stats) {
  Printer full(gen.rng(), false), minimal(gen.rng(), true);
  const std::string src_full = full.print(tree);
  const std::string src_min = minimal.print(tree);
  SCOPED_TRACE("full: " + src_full + "\nminimal: " + src_min);
  const Expression e = Expression::compile(src_full);
  const Expression m = Expression::compile(src_min);
  ++stats.trees;
  stats.polynomial += e.is_polynomial() ? 1 : 0;
  std::uniform_real_distribution<double> u(-1.5, 1.5);
  for (int k = 0; k < 6; ++k) {
    const double x = u(gen.rng()), y = u(gen.rng());
    double scale = 0.0;
    const double ref = oracle(tree, x, y, scale);
    if (!std::isfinite(ref) || scale > 1e6) {
      ++stats.skipped;
      continue;
    }
    ++stats.points;
    const double v = e.value(x, y);
    const PlanarGrad g = e.eval_grad(x, y);
    const PlanarHessian h = e.eval_hessian(x, y);
    // The independent oracle (ulp-level differences only: ipow vs std::pow).
    EXPECT_LE(std::fabs(v - ref), 1e-10 * (1.0 + scale)) << "at (" << x << ", " << y << ")";
    // Minimal and full parenthesisation parse to the same tree: same bits.
    EXPECT_EQ(m.value(x, y), v);
    // One value, whichever the entry point; grad agrees between orders.
    EXPECT_EQ(g.value, v);
    EXPECT_EQ(h.value, v);
    EXPECT_EQ(h.dx, g.dx);
    EXPECT_EQ(h.dy, g.dy);
    // Gradient = finite differences of the value.
    const double hstep = 1e-4;
    const double fdx = fd([&](double t) { return e.value(t, y); }, x, hstep);
    const double fdy = fd([&](double t) { return e.value(x, t); }, y, hstep);
    const double tol_g = 1e-6 * (1.0 + std::fabs(g.dx) + std::fabs(g.dy) + 1e-3 * scale);
    EXPECT_NEAR(g.dx, fdx, tol_g) << "at (" << x << ", " << y << ")";
    EXPECT_NEAR(g.dy, fdy, tol_g) << "at (" << x << ", " << y << ")";
    // Hessian = finite differences of the exact gradient.
    const double fxx = fd([&](double t) { return e.eval_grad(t, y).dx; }, x, hstep);
    const double fxy = fd([&](double t) { return e.eval_grad(x, t).dx; }, y, hstep);
    const double fyx = fd([&](double t) { return e.eval_grad(t, y).dy; }, x, hstep);
    const double fyy = fd([&](double t) { return e.eval_grad(x, t).dy; }, y, hstep);
    const double tol_h = 1e-5 * (1.0 + std::fabs(h.dxx) + std::fabs(h.dxy) + std::fabs(h.dyy) +
                                 1e-3 * scale);
    EXPECT_NEAR(h.dxx, fxx, tol_h) << "at (" << x << ", " << y << ")";
    EXPECT_NEAR(h.dxy, fxy, tol_h) << "at (" << x << ", " << y << ")";
    EXPECT_NEAR(h.dxy, fyx, tol_h) << "at (" << x << ", " << y << ")";
    EXPECT_NEAR(h.dyy, fyy, tol_h) << "at (" << x << ", " << y << ")";
  }
}

TEST(ExpressionProperty, RandomTreesMatchOracleAndFiniteDifferences) {
  Generator gen(0x5eed'0001);
  PropertyStats stats;
  for (int k = 0; k < 400; ++k) {
    const TreeP t = gen.generate(1 + k % 4, false);
    check_tree(*t, gen, stats);
    if (::testing::Test::HasFailure()) break;
  }
  // The oracle must actually have been exercised on most samples.
  EXPECT_GT(stats.points, 400 * 6 * 3 / 4);
}

TEST(ExpressionProperty, RandomPolynomialsMatchOracleAndFiniteDifferences) {
  Generator gen(0x5eed'0002);
  PropertyStats stats;
  for (int k = 0; k < 300; ++k) {
    const TreeP t = gen.generate(1 + k % 4, true);
    check_tree(*t, gen, stats);
    if (::testing::Test::HasFailure()) break;
  }
  // Both evaluation paths were covered: the polynomial fast path and the
  // tape (products of sums stay on the tape).
  EXPECT_GT(stats.polynomial, 50);
  EXPECT_LT(stats.polynomial, stats.trees);
  EXPECT_GT(stats.points, 300 * 6 * 3 / 4);
}

TEST(ExpressionProperty, GradientMatchesFiniteDifferencesAtSeededPoints) {
  // Fixed, realistic curves over many seeded points.
  const char* sources[] = {
      "0.3*x^4 - 0.03*x^2*y^2 + 0.3*y^4 - 1",
      "0.5*sin(x) + 0.2*y",
      "-0.5*(x^2 + y^2) - 1",
      "(x^2 + y^2)^2 - 2*(x^2 - y^2) + 0.5",
      "sqrt(1 + x^2 + y^2) * exp(-0.1*x*y) - atan2(y, 2 + cos(x))",
      "x^2/(1 + y^2) + tanh(x - y)^3 + pow(2, x/3) + log(2 + sin(x*y))",
  };
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (const char* s : sources) {
    SCOPED_TRACE(s);
    const Expression e = Expression::compile(s);
    for (int k = 0; k < 200; ++k) {
      const double x = u(rng), y = u(rng);
      const PlanarHessian h = e.eval_hessian(x, y);
      const double fdx = fd([&](double t) { return e.value(t, y); }, x, 1e-4);
      const double fdy = fd([&](double t) { return e.value(x, t); }, y, 1e-4);
      EXPECT_NEAR(h.dx, fdx, 1e-6 * (1 + std::fabs(h.dx)));
      EXPECT_NEAR(h.dy, fdy, 1e-6 * (1 + std::fabs(h.dy)));
      const double fxy = fd([&](double t) { return e.eval_grad(t, y).dy; }, x, 1e-4);
      EXPECT_NEAR(h.dxy, fxy, 1e-5 * (1 + std::fabs(h.dxy)));
    }
  }
}

}  // namespace
}  // namespace perimeter::curve
