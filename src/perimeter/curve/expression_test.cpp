// SPDX-License-Identifier: MIT
// Tests of curve::Expression: hand-derived values and derivatives, the
// paper's polynomial, the error messages (column and reason), and evaluation
// (allocation-free, thread-safe, IEEE domain errors). The random-tree
// property tests are in expression_property_test.cpp.
#include "perimeter/curve/expression.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <new>
#include <numbers>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/curve.hpp"
#include "perimeter/curve/expression_function.hpp"

// Counts heap allocations, to show that evaluation never allocates.
namespace {
std::atomic<long> g_allocations{0};
}  // namespace

// free() on memory from this malloc-backed operator new is correct; g++ 12
// cannot see that the pair matches.
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wmismatched-new-delete"
void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
#pragma GCC diagnostic pop

namespace perimeter::curve {
namespace {

constexpr double kPi = std::numbers::pi;
const double kLn2 = std::log(2.0);

// |a - b| <= tol * max(1, |b|).
::testing::AssertionResult near(double a, double b, double tol) {
  if (std::fabs(a - b) <= tol * std::max(1.0, std::fabs(b))) return ::testing::AssertionSuccess();
  char buf[160];
  std::snprintf(buf, sizeof buf, "%.17g vs expected %.17g (diff %.3g, tol %.3g)", a, b,
                std::fabs(a - b), tol);
  return ::testing::AssertionFailure() << buf;
}

// ---------------------------------------------------------------------------
// Hand-derived values and derivatives.

struct HandCase {
  const char* source;
  double x, y;
  PlanarHessian expected;  // value, dx, dy, dxx, dxy, dyy
};

void check_hand_case(const HandCase& c) {
  SCOPED_TRACE(std::string("source: ") + c.source);
  const Expression e = Expression::compile(c.source);
  const PlanarHessian h = e.eval_hessian(c.x, c.y);
  const PlanarGrad g = e.eval_grad(c.x, c.y);
  const double tol = 1e-14;
  EXPECT_TRUE(near(e.value(c.x, c.y), c.expected.value, tol));
  EXPECT_TRUE(near(g.value, c.expected.value, tol));
  EXPECT_TRUE(near(g.dx, c.expected.dx, tol));
  EXPECT_TRUE(near(g.dy, c.expected.dy, tol));
  EXPECT_TRUE(near(h.value, c.expected.value, tol));
  EXPECT_TRUE(near(h.dx, c.expected.dx, tol));
  EXPECT_TRUE(near(h.dy, c.expected.dy, tol));
  EXPECT_TRUE(near(h.dxx, c.expected.dxx, tol));
  EXPECT_TRUE(near(h.dxy, c.expected.dxy, tol));
  EXPECT_TRUE(near(h.dyy, c.expected.dyy, tol));
}

TEST(ExpressionHand, OperatorsAndPowers) {
  const HandCase cases[] = {
      // x^2 y + sin x at (1, 2): value 2 + sin 1; dx = 2xy + cos x = 4 + cos 1;
      // dy = x^2 = 1; dxx = 2y - sin x = 4 - sin 1; dxy = 2x = 2; dyy = 0.
      {"x^2*y + sin(x)", 1, 2, {2 + std::sin(1.0), 4 + std::cos(1.0), 1, 4 - std::sin(1.0), 2, 0}},
      // x + y: gradient (1, 1), Hessian 0.
      {"x + y", 0.5, -1.5, {-1, 1, 1, 0, 0, 0}},
      // x - 2y at (3, 1): 1; (1, -2).
      {"x - 2*y", 3, 1, {1, 1, -2, 0, 0, 0}},
      // xy at (3, -2): -6; (y, x) = (-2, 3); dxy = 1.
      {"x*y", 3, -2, {-6, -2, 3, 0, 1, 0}},
      // x/y at (3, 2): 1.5; dx = 1/y = 0.5; dy = -x/y^2 = -0.75; dxx = 0;
      // dxy = -1/y^2 = -0.25; dyy = 2x/y^3 = 0.75.
      {"x/y", 3, 2, {1.5, 0.5, -0.75, 0, -0.25, 0.75}},
      // 3/x at x = 2: 1.5; -3/x^2 = -0.75; 6/x^3 = 0.75.
      {"3/x", 2, 0, {1.5, -0.75, 0, 0.75, 0, 0}},
      // x/4 at 2: 0.5; 0.25.
      {"x/4", 2, 0, {0.5, 0.25, 0, 0, 0, 0}},
      // 5 - x at 2: 3; -1.
      {"5 - x", 2, 0, {3, -1, 0, 0, 0, 0}},
      // -x^2 = -(x^2) at 3: -9; -2x = -6; -2.
      {"-x^2", 3, 0, {-9, -6, 0, -2, 0, 0}},
      // x^3 at -2 (negative base, integer power, no NaN): -8; 3x^2 = 12; 6x = -12.
      {"x^3", -2, 0, {-8, 12, 0, -12, 0, 0}},
      {"pow(x, 3)", -2, 0, {-8, 12, 0, -12, 0, 0}},
      // x^-2 at 2: 0.25; -2x^-3 = -0.25; 6x^-4 = 0.375.
      {"x^-2", 2, 0, {0.25, -0.25, 0, 0.375, 0, 0}},
      // x^0.5 at 4: 2; 0.5 x^-0.5 = 0.25; -0.25 x^-1.5 = -1/32.
      {"x^0.5", 4, 0, {2, 0.25, 0, -0.03125, 0, 0}},
      // x^1.5 at 4: 8; 1.5 x^0.5 = 3; 0.75 x^-0.5 = 0.375.
      {"x^1.5", 4, 0, {8, 3, 0, 0.375, 0, 0}},
      // 2^x at 3: 8; 8 ln 2; 8 ln^2 2.
      {"2^x", 3, 0, {8, 8 * kLn2, 0, 8 * kLn2 * kLn2, 0, 0}},
      // x^y at (2, 3): 8; dx = y x^(y-1) = 12; dy = x^y ln x = 8 ln 2;
      // dxx = y (y-1) x^(y-2) = 12; dxy = x^(y-1) (1 + y ln x) = 4 (1 + 3 ln 2);
      // dyy = x^y ln^2 x = 8 ln^2 2.
      {"x^y", 2, 3, {8, 12, 8 * kLn2, 12, 4 * (1 + 3 * kLn2), 8 * kLn2 * kLn2}},
      {"pow(x, y)", 2, 3, {8, 12, 8 * kLn2, 12, 4 * (1 + 3 * kLn2), 8 * kLn2 * kLn2}},
      // x^0 = 1 everywhere, derivative exactly 0 (even at x = 0).
      {"x^0", 0, 0, {1, 0, 0, 0, 0, 0}},
      // x^1 = x.
      {"y^1", 0, 5, {5, 0, 1, 0, 0, 0}},
      // (x y)^2 = x^2 y^2 at (1, 2): 4; dx = 2 x y^2 = 8; dy = 2 x^2 y = 4;
      // dxx = 2 y^2 = 8; dxy = 4 x y = 8; dyy = 2 x^2 = 2.
      {"(x*y)^2", 1, 2, {4, 8, 4, 8, 8, 2}},
      // (x + y)(x - y) = x^2 - y^2 at (3, 1): 8; (2x, -2y) = (6, -2); (2, 0, -2).
      {"(x + y)*(x - y)", 3, 1, {8, 6, -2, 2, 0, -2}},
      // pi x at 2: 2 pi; pi.
      {"pi*x", 2, 0, {2 * kPi, kPi, 0, 0, 0, 0}},
      // Unary plus and double minus are the identity.
      {"+x", 7, 0, {7, 1, 0, 0, 0, 0}},
      {"- -x", 7, 0, {7, 1, 0, 0, 0, 0}},
      // 2 * -x at 3: -6; -2.
      {"2*-x", 3, 0, {-6, -2, 0, 0, 0, 0}},
  };
  for (const HandCase& c : cases) check_hand_case(c);
}

TEST(ExpressionHand, Functions) {
  const double t4 = std::tan(0.4), h7 = std::tanh(0.7), e6 = std::exp(0.6);
  const HandCase cases[] = {
      // sin(xy) at (1, 0.5): sin .5; dx = y cos(xy); dy = x cos(xy);
      // dxx = -y^2 sin(xy); dxy = cos(xy) - xy sin(xy); dyy = -x^2 sin(xy).
      {"sin(x*y)", 1, 0.5,
       {std::sin(0.5), 0.5 * std::cos(0.5), std::cos(0.5), -0.25 * std::sin(0.5),
        std::cos(0.5) - 0.5 * std::sin(0.5), -std::sin(0.5)}},
      // cos x: -sin x, -cos x.
      {"cos(x)", 0.3, 0, {std::cos(0.3), -std::sin(0.3), 0, -std::cos(0.3), 0, 0}},
      // tan x: 1 + tan^2, 2 tan (1 + tan^2).
      {"tan(x)", 0.4, 0, {t4, 1 + t4 * t4, 0, 2 * t4 * (1 + t4 * t4), 0, 0}},
      // exp(2x) at .3: e^.6; 2 e^.6; 4 e^.6.
      {"exp(2*x)", 0.3, 0, {e6, 2 * e6, 0, 4 * e6, 0, 0}},
      // log x at 2: ln 2; 1/x = .5; -1/x^2 = -.25.
      {"log(x)", 2, 0, {kLn2, 0.5, 0, -0.25, 0, 0}},
      // sqrt(y) at 4: 2; 1/(2 sqrt) = .25; -1/(4 y^1.5) = -1/32.
      {"sqrt(y)", 0, 4, {2, 0, 0.25, 0, 0, -0.03125}},
      // tanh x: 1 - tanh^2, -2 tanh (1 - tanh^2).
      {"tanh(x)", 0.7, 0, {h7, 1 - h7 * h7, 0, -2 * h7 * (1 - h7 * h7), 0, 0}},
      // atan2(y, x) at (1, 2), q = x^2 + y^2 = 5: dx = -y/q = -.4; dy = x/q = .2;
      // dxx = 2xy/q^2 = .16; dxy = (y^2 - x^2)/q^2 = .12; dyy = -2xy/q^2 = -.16.
      {"atan2(y, x)", 1, 2, {std::atan2(2.0, 1.0), -0.4, 0.2, 0.16, 0.12, -0.16}},
      // atan2(x, 1) = atan x at 1: pi/4; 1/(1 + x^2) = .5; -2x/(1 + x^2)^2 = -.5.
      {"atan2(x, 1)", 1, 0, {kPi / 4, 0.5, 0, -0.5, 0, 0}},
      // exp(sin x) at 0: 1; cos(0) e^0 = 1; (cos^2 - sin) e^sin = 1.
      {"exp(sin(x))", 0, 0, {1, 1, 0, 1, 0, 0}},
      // log(1 + x^2) at 1: ln 2; 2x/(1 + x^2) = 1; (2 - 2x^2)/(1 + x^2)^2 = 0.
      {"log(1 + x^2)", 1, 0, {kLn2, 1, 0, 0, 0, 0}},
  };
  for (const HandCase& c : cases) check_hand_case(c);
}

TEST(ExpressionHand, PrecedenceAndAssociativity) {
  struct C {
    const char* source;
    double value;
  };
  const C cases[] = {
      {"2*3+4", 10},    {"2+3*4", 14},      {"(2+3)*4", 20},  {"8/4/2", 1},   // left-assoc
      {"8-4-2", 2},     {"2^3^2", 512},     {"(2^3)^2", 64},  {"-2^2", -4},   // -(2^2)
      {"(-2)^2", 4},    {"2^-1", 0.5},      {"3 - -2", 5},    {"-3*2", -6},
      {"2*3^2", 18},    {"2^2*3", 12},      {"1 + 2*2^2/4", 3}, {"-2^-2", -0.25},
      {"2^3^0", 2},     {"6/2*3", 9},       {"2.5E+4", 25000}, {".5", 0.5},
      {"1e-3", 0.001},  {"2.", 2},          {"1.5e2", 150},   {"pi", kPi},
      {" \t 1 \n +\r2 ", 3}, {"((((7))))", 7}, {"pow(2, 10)", 1024}, {"sqrt(16)", 4},
  };
  for (const C& c : cases) {
    SCOPED_TRACE(c.source);
    const Expression e = Expression::compile(c.source);
    EXPECT_EQ(e.value(0.3, 0.7), c.value);
    // A constant expression folds to one constant: zero gradient.
    const PlanarHessian h = e.eval_hessian(0.3, 0.7);
    EXPECT_EQ(h.dx, 0.0);
    EXPECT_EQ(h.dy, 0.0);
    EXPECT_EQ(h.dxx, 0.0);
  }
}

// ---------------------------------------------------------------------------
// The paper's polynomial against the hand-written PaperAlpha1 / PaperPhi.

TEST(ExpressionPaper, MatchesHandWrittenPolynomial) {
  const Curve paper = make_paper_curve();
  const Expression fast = Expression::compile("0.3*x^4 - 0.03*x^2*y^2 + 0.3*y^4 - 1");
  // The same function forced onto the general tape (0*sin(x) is exactly 0).
  const Expression tape = Expression::compile("0.3*x^4 - 0.03*x^2*y^2 + 0.3*y^4 - 1 + 0*sin(x)");
  const Expression round_trip = Expression::compile(paper.alpha1().to_expression());
  const Expression phi = Expression::compile("-0.5*(x^2 + y^2) - 1");
  const Expression phi_round_trip = Expression::compile(paper.phi().to_expression());
  EXPECT_TRUE(fast.is_polynomial());
  EXPECT_FALSE(tape.is_polynomial());
  EXPECT_TRUE(phi.is_polynomial());

  std::mt19937_64 rng(20240517);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int k = 0; k < 2000; ++k) {
    const double x = u(rng), y = u(rng);
    const double x2 = x * x, y2 = y * y;
    // Relative to the size of the terms (alpha1 itself crosses 0 on the curve).
    const double sv = 0.3 * x2 * x2 + 0.03 * x2 * y2 + 0.3 * y2 * y2 + 1;
    const double sdx = 1.2 * std::fabs(x) * x2 + 0.06 * std::fabs(x) * y2;
    const double sdy = 1.2 * std::fabs(y) * y2 + 0.06 * std::fabs(y) * x2;
    const double shh = 3.6 * (x2 + y2) + 0.12 * (x2 + y2 + std::fabs(x * y));
    const PlanarHessian ref = paper.alpha1().eval_hessian(x, y);
    for (const Expression* e : {&fast, &tape, &round_trip}) {
      const PlanarHessian h = e->eval_hessian(x, y);
      const PlanarGrad g = e->eval_grad(x, y);
      EXPECT_LE(std::fabs(h.value - ref.value), 1e-14 * sv);
      EXPECT_LE(std::fabs(g.value - ref.value), 1e-14 * sv);
      EXPECT_LE(std::fabs(g.dx - ref.dx), 1e-14 * sdx);
      EXPECT_LE(std::fabs(g.dy - ref.dy), 1e-14 * sdy);
      EXPECT_LE(std::fabs(h.dxx - ref.dxx), 1e-14 * shh);
      EXPECT_LE(std::fabs(h.dxy - ref.dxy), 1e-14 * shh);
      EXPECT_LE(std::fabs(h.dyy - ref.dyy), 1e-14 * shh);
    }
    const PlanarHessian pref = paper.phi().eval_hessian(x, y);
    for (const Expression* e : {&phi, &phi_round_trip}) {
      const PlanarHessian h = e->eval_hessian(x, y);
      const double sp = 0.5 * (x2 + y2) + 1;
      EXPECT_LE(std::fabs(h.value - pref.value), 1e-14 * sp);
      EXPECT_LE(std::fabs(h.dx - pref.dx), 1e-14 * std::fabs(x));
      EXPECT_LE(std::fabs(h.dy - pref.dy), 1e-14 * std::fabs(y));
      EXPECT_EQ(h.dxx, pref.dxx);
      EXPECT_EQ(h.dxy, pref.dxy);
      EXPECT_EQ(h.dyy, pref.dyy);
    }
  }
}

// ---------------------------------------------------------------------------
// Errors: exact column and a reason that names the problem.

struct ErrorCase {
  std::string source;
  std::size_t column;
  std::vector<std::string> reason_contains;
};

TEST(ExpressionErrors, ColumnAndReason) {
  const ErrorCase cases[] = {
      {"x + * y", 5, {"unexpected `*`", "expected a number"}},
      {"0.5*z", 5, {"`z` is not allowed", "x and y", "alpha2 = sigma*z - phi"}},
      {"foo(x)", 1, {"unknown function `foo`", "sin", "atan2", "pow"}},
      {"1 + foo", 5, {"unknown name `foo`", "x and y", "pi", "sqrt"}},
      {"atan2(x)", 1, {"wrong number of arguments for `atan2`", "expected 2, got 1"}},
      {"sin(x, y)", 1, {"wrong number of arguments for `sin`", "expected 1, got 2"}},
      {"pow()", 1, {"`pow`", "expected 2, got 0"}},
      {"(x + 1", 7, {"missing `)`", "column 1"}},
      {"2*sin(x", 8, {"missing `)`", "`sin`", "column 6"}},
      {"", 1, {"empty expression"}},
      {"  \t ", 1, {"empty expression"}},
      {"x 2", 3, {"expected an operator", "found `2`", "implicit multiplication"}},
      {"2x", 2, {"found `x`", "implicit multiplication"}},
      {"(x y)", 4, {"`)`", "column 1", "found `y`"}},
      {"x +", 4, {"unexpected end", "after `+`"}},
      {"sin(", 5, {"unexpected end", "after `(`"}},
      {"1e999", 1, {"`1e999`", "out of range"}},
      {"x + 1e-999", 5, {"`1e-999`", "out of range"}},
      {"x # y", 3, {"unexpected character `#`"}},
      {"x = 1", 3, {"unexpected character `=`", "not an equation"}},
      {"x\xC2\xB7y", 2, {"unexpected byte 0xC2", "ASCII"}},
      {"x)", 2, {"unmatched `)`"}},
      {"x, y", 2, {"`,`", "outside"}},
      {"sin x", 5, {"expected `(` after the function name `sin`", "found `x`"}},
      {"cos", 4, {"expected `(` after the function name `cos`", "the end"}},
      {"X^2", 1, {"unknown name `X`", "case-sensitive", "`x`"}},
      {"Sin(x)", 1, {"unknown function `Sin`", "did you mean `sin`"}},
      {"e^x", 1, {"unknown name `e`", "exp"}},
      {"x**2", 3, {"unexpected `*`", "^"}},
      {"1.2.3", 1, {"malformed number", "one decimal point"}},
      {"2e+", 1, {"malformed number `2e+`", "exponent needs digits"}},
      {"x + .", 5, {"malformed number"}},
  };
  for (const ErrorCase& c : cases) {
    SCOPED_TRACE("source: \"" + c.source + "\"");
    try {
      (void)Expression::compile(c.source);
      ADD_FAILURE() << "no error";
    } catch (const ExpressionError& err) {
      EXPECT_EQ(err.column(), c.column) << err.what();
      for (const std::string& part : c.reason_contains)
        EXPECT_NE(err.reason().find(part), std::string::npos)
            << "reason \"" << err.reason() << "\" lacks \"" << part << "\"";
      EXPECT_EQ(std::string(err.what()), "column " + std::to_string(c.column) + ": " + err.reason());
    }
  }
}

TEST(ExpressionErrors, IsAnInputError) {
  // The CLI maps InputError to exit status 2.
  EXPECT_THROW((void)Expression::compile("x +"), perimeter::InputError);
  EXPECT_THROW((void)make_expression_function("0.5*z"), ExpressionError);
}

// CSE (expression_emit.cpp) reuses a slot only for an identical
// instruction, and never rewrites a shared slot in place: the fused forms
// (a + c b, -(c v), c (v^n)) stay right when their operand is also used
// elsewhere, and every result is the bits of the expression written out.
TEST(ExpressionCse, SharedSlotsAreNeverRewrittenAndResultsAreUnchanged) {
  struct Case {
    const char* src;
    double (*f)(double, double);
  };
  const Case cases[] = {
      {"x^2 + -(x^2)", [](double x, double) { return x * x + -(x * x); }},
      {"2*x + y + 2*x", [](double x, double y) { return 2 * x + y + 2 * x; }},
      {"y - 3*x + 3*x", [](double x, double y) { return y - 3 * x + 3 * x; }},
      {"-(2*x) * (2*x)", [](double x, double) { return -(2 * x) * (2 * x); }},
      {"3*(x^5) + x^5", [](double x, double) { return 3 * std::pow(x, 5) + std::pow(x, 5); }},
      // the shared slot is the last producer when the fusion is tried (sin:
      // not a polynomial, so the tape runs, not the polynomial fast path):
      {"sin(x)^5 + 3*(sin(x)^5)", [](double x, double) { return std::pow(std::sin(x), 5) + 3 * std::pow(std::sin(x), 5); }},
      {"sin(x)^2 + 3*(sin(x)^2)", [](double x, double) { return std::sin(x) * std::sin(x) + 3 * (std::sin(x) * std::sin(x)); }},
      {"2*sin(x) + y*(-(2*sin(x)))", [](double x, double y) { return 2 * std::sin(x) + y * (-(2 * std::sin(x))); }},
      {"2*sin(x) + (y + 2*sin(x))", [](double x, double y) { return 2 * std::sin(x) + (y + 2 * std::sin(x)); }},
      {"2*sin(x) + (y - 2*sin(x))", [](double x, double y) { return 2 * std::sin(x) + (y - 2 * std::sin(x)); }},
      {"((x+1)/2)^2 + ((x+1)/2)*((y-1)/2) + ((y-1)/2)^2",
       [](double x, double y) { return ((x + 1) / 2) * ((x + 1) / 2) + ((x + 1) / 2) * ((y - 1) / 2) + ((y - 1) / 2) * ((y - 1) / 2); }},
      {"sin(x*y) + cos(x*y) * sin(x*y)", [](double x, double y) { return std::sin(x * y) + std::cos(x * y) * std::sin(x * y); }},
  };
  for (const Case& c : cases) {
    const Expression e = Expression::compile(c.src);
    for (const double x : {-1.3, 0.4, 2.0})
      for (const double y : {-0.7, 0.9}) EXPECT_NEAR(e.value(x, y), c.f(x, y), 1e-12 * (1 + std::abs(c.f(x, y)))) << c.src;
  }
  // The scaled coordinates of a fitted curve appear once on the tape.
  const Expression u = Expression::compile("((x-1.5)/2.5)^2 + ((x-1.5)/2.5)*y + ((x-1.5)/2.5)");
  EXPECT_LE(u.tape_size(), 6u);  // add_c, div_c, sq, mul, add, add
}

TEST(ExpressionErrors, TapeCapacityBoundary) {
  // n distinct terms sin(x+1) + ... + sin(x+n): n add_c, n sines and n - 1
  // additions, i.e. 3n - 1 instructions plus the x and y slots = 3n + 1 slots.
  const auto sum_of_sines = [](int n) {
    std::string s = "sin(x+1)";
    for (int k = 2; k <= n; ++k) s += "+sin(x+" + std::to_string(k) + ")";
    return s;
  };
  const int n_max = static_cast<int>(Expression::max_slots - 1) / 3;  // 3n + 1 <= 512
  const Expression ok = Expression::compile(sum_of_sines(n_max));
  EXPECT_EQ(ok.tape_size(), static_cast<std::size_t>(3 * n_max - 1));
  double want = 0.0;
  for (int k = 1; k <= n_max; ++k) want += std::sin(0.5 + k);
  EXPECT_NEAR(ok.value(0.5, 0.0), want, 1e-12 * n_max);
  try {
    (void)Expression::compile(sum_of_sines(n_max + 1));
    ADD_FAILURE() << "no error";
  } catch (const ExpressionError& err) {
    EXPECT_EQ(err.column(), 1u);
    EXPECT_NE(err.reason().find("too large"), std::string::npos) << err.reason();
    EXPECT_NE(err.reason().find("512"), std::string::npos) << err.reason();
  }
  // A repeated subexpression is computed once (CSE): sin(x) + ... + sin(x),
  // 300 times, is one sine and 299 additions (599 instructions without CSE: too large).
  std::string same = "sin(x)";
  for (int k = 1; k < 300; ++k) same += "+sin(x)";
  const Expression cse = Expression::compile(same);
  EXPECT_EQ(cse.tape_size(), 300u);
  EXPECT_NEAR(cse.value(0.5, 0.0), 300 * std::sin(0.5), 1e-12 * 300);
  // A repeated subtree whose first copy a fusion would rewrite (the scale c
  // of c*exp(-(y-b)^2*g) absorbed into the square) is still computed once:
  // value numbering on the tree, before emission. A sum of Gaussians on a
  // 6 x 6 grid, sum_i X_i sum_j c_ij Y_j (perimeter fit's blob model), has
  // 12 exp chains of 4 instructions, 36 multiply-adds and 6 products, 5 sums:
  // 95 at most, against 192 when each column recomputes the Y_j; and the
  // same bits as the terms compiled one by one and added in the same order.
  {
    auto Y = [](int j) { return "exp(-(y-(" + std::to_string(j) + ".5))^2*3.7)"; };
    auto X = [](int i) { return "exp(-(x-(" + std::to_string(i) + ".25))^2*3.7)"; };
    std::string grid = "0";
    std::vector<std::pair<Expression, std::vector<Expression>>> parts;
    for (int i = 0; i < 6; ++i) {
      std::string inner = "0";
      parts.emplace_back(Expression::compile(X(i)), std::vector<Expression>{});
      for (int j = 0; j < 6; ++j) {
        const std::string term = "0." + std::to_string(j + 3) + "*" + Y(j);
        inner = "(" + inner + "+" + term + ")";
        parts.back().second.push_back(Expression::compile(term));
      }
      grid = "(" + grid + "+" + X(i) + "*" + inner + ")";
    }
    const Expression g = Expression::compile(grid);
    EXPECT_LE(g.tape_size(), 95u);
    for (const auto& [x, y] : {std::pair{1.3, 2.2}, std::pair{-0.4, 4.9}, std::pair{3.0, 0.5}}) {
      const PlanarGrad got = g.eval_grad(x, y);
      double v = 0.0, dx = 0.0, dy = 0.0;
      for (const auto& [xe, terms] : parts) {
        double iv = 0.0, idy = 0.0;  // the inner sum (a function of y)
        for (const Expression& t : terms) {
          const PlanarGrad tg = t.eval_grad(x, y);
          iv += tg.value;
          idy += tg.dy;
        }
        const PlanarGrad X = xe.eval_grad(x, y);
        v += X.value * iv;
        dx += X.dx * iv;
        dy += X.value * idy;
      }
      EXPECT_EQ(got.value, v) << x << ", " << y;
      EXPECT_EQ(got.dx, dx) << x << ", " << y;
      EXPECT_EQ(got.dy, dy) << x << ", " << y;
    }
  }
  // Constant subtrees fold away and take no slot.
  std::string folded = "x";
  for (int k = 0; k < 600; ++k) folded += "+(1*2)";
  EXPECT_THROW((void)Expression::compile(folded), ExpressionError);  // 600 add_c: too large
  std::string constants = "x + (1";
  for (int k = 0; k < 600; ++k) constants += "+1";
  constants += ")";
  const Expression c = Expression::compile(constants);
  EXPECT_EQ(c.tape_size(), 1u);  // x + 601
  EXPECT_EQ(c.value(0.5, 0), 601.5);
}

TEST(ExpressionErrors, DeepNesting) {
  const std::string deep = std::string(300, '(') + "x" + std::string(300, ')');
  try {
    (void)Expression::compile(deep);
    ADD_FAILURE() << "no error";
  } catch (const ExpressionError& err) {
    EXPECT_NE(err.reason().find("too deeply nested"), std::string::npos) << err.reason();
    EXPECT_EQ(err.column(), 257u);  // the 257th `(` opens level 257 > 256
  }
  const std::string fine = std::string(100, '(') + "x" + std::string(100, ')');
  EXPECT_EQ(Expression::compile(fine).value(3, 0), 3.0);
  EXPECT_THROW((void)Expression::compile(std::string(100000, '-') + "x"), ExpressionError);
}

// ---------------------------------------------------------------------------
// Accessors, the PlanarFunction wrapper, allocation-freedom and threads.

TEST(Expression, UsesVariableAndSource) {
  const Expression e = Expression::compile("x^2 + 1");
  EXPECT_TRUE(e.uses_variable('x'));
  EXPECT_FALSE(e.uses_variable('y'));
  EXPECT_FALSE(e.uses_variable('z'));
  EXPECT_EQ(e.source(), "x^2 + 1");
  const Expression f = Expression::compile("pi*2");
  EXPECT_FALSE(f.uses_variable('x'));
  EXPECT_FALSE(f.uses_variable('y'));
  EXPECT_TRUE(Expression::compile("0*y").uses_variable('y'));
}

TEST(Expression, FoldsAndFusesToAShortTape) {
  // 0.5 sin(x) + 0.2 y: sin; scale by 0.5; a fused multiply-add for + 0.2 y.
  EXPECT_EQ(Expression::compile("0.5*sin(x) + 0.2*y").tape_size(), 3u);
  // (2*pi)*x: the constant folds, one mul_c.
  EXPECT_EQ(Expression::compile("(2*pi)*x").tape_size(), 1u);
  // Everything constant: a single constant instruction.
  EXPECT_EQ(Expression::compile("sin(pi/2)*exp(0)").tape_size(), 1u);
  EXPECT_EQ(Expression::compile("sin(pi/2)*exp(0)").value(9, 9), 1.0);
}

TEST(ExpressionFunctionTest, WrapsTheExpression) {
  const auto f = make_expression_function("0.5*sin(x) + 0.2*y");
  EXPECT_EQ(f->to_expression(), "0.5*sin(x) + 0.2*y");
  // phi = 0.5 sin x + 0.2 y at (1, 2): 0.5 sin 1 + 0.4; (0.5 cos 1, 0.2);
  // dxx = -0.5 sin 1.
  const PlanarHessian h = f->eval_hessian(1, 2);
  EXPECT_TRUE(near(h.value, 0.5 * std::sin(1.0) + 0.4, 1e-15));
  EXPECT_TRUE(near(h.dx, 0.5 * std::cos(1.0), 1e-15));
  EXPECT_TRUE(near(h.dy, 0.2, 1e-15));
  EXPECT_TRUE(near(h.dxx, -0.5 * std::sin(1.0), 1e-15));
  EXPECT_EQ(h.dxy, 0.0);
  EXPECT_EQ(h.dyy, 0.0);
  // to_expression() parses back to the same function.
  const Expression back = Expression::compile(f->to_expression());
  EXPECT_EQ(back.value(0.3, -0.4), f->eval_grad(0.3, -0.4).value);

  // In a Curve: alpha2 = sigma z - phi (eq. (2)).
  const Curve curve(make_expression_function("x^2 + y^2 - 1"), f, 2.0);
  const CurveSample s = curve.evaluate(Vec3(1, 2, 3));
  EXPECT_TRUE(near(s.alpha1, 4.0, 1e-15));
  EXPECT_TRUE(near(s.alpha2, 6.0 - (0.5 * std::sin(1.0) + 0.4), 1e-15));
  EXPECT_TRUE(near(s.grad_alpha2.x(), -0.5 * std::cos(1.0), 1e-15));
}

TEST(Expression, EvaluationNeverAllocates) {
  const Expression poly = Expression::compile("0.3*x^4 - 0.03*x^2*y^2 + 0.3*y^4 - 1");
  const Expression tape = Expression::compile("x^y + atan2(y, x) * sqrt(exp(x)) / (1 + y^2)");
  double sink = 0.0;
  const long before = g_allocations.load();
  for (int k = 0; k < 1000; ++k) {
    const double x = 0.5 + 1e-3 * k, y = -0.25 + 1e-3 * k;
    for (const Expression* e : {&poly, &tape}) {
      sink += e->value(x, y);
      sink += e->eval_grad(x, y).dx;
      sink += e->eval_hessian(x, y).dxy;
    }
  }
  const long after = g_allocations.load();
  EXPECT_EQ(after, before);
  EXPECT_TRUE(std::isfinite(sink));
}

TEST(Expression, ConcurrentEvaluationMatchesSequential) {
  const Expression e = Expression::compile("sin(3*x)*cos(2*y) + x^3/(1 + y^2) - tanh(x*y)");
  constexpr int n = 20000;
  std::vector<double> xs(n), ref(n), a(n), b(n);
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-2, 2);
  for (double& v : xs) v = u(rng);
  for (int k = 0; k < n; ++k) ref[k] = e.eval_hessian(xs[k], xs[n - 1 - k]).dxy;
  const auto work = [&](std::vector<double>& out) {
    for (int k = 0; k < n; ++k) out[k] = e.eval_hessian(xs[k], xs[n - 1 - k]).dxy;
  };
  std::thread t1(work, std::ref(a)), t2(work, std::ref(b));
  t1.join();
  t2.join();
  EXPECT_EQ(a, ref);
  EXPECT_EQ(b, ref);
}

TEST(Expression, DomainErrorsFollowIeee) {
  // log of a negative: NaN; sqrt at 0: value 0, derivative +inf; the caller
  // checks finiteness.
  EXPECT_TRUE(std::isnan(Expression::compile("log(x)").value(-1, 0)));
  const PlanarGrad g = Expression::compile("sqrt(x)").eval_grad(0, 0);
  EXPECT_EQ(g.value, 0.0);
  EXPECT_TRUE(std::isinf(g.dx));
  // A negative base with a constant integer exponent stays finite.
  const PlanarHessian h = Expression::compile("x^5").eval_hessian(-1, 0);
  EXPECT_EQ(h.value, -1.0);  // (-1)^5
  EXPECT_EQ(h.dx, 5.0);      // 5 x^4
  EXPECT_EQ(h.dxx, -20.0);   // 20 x^3
}

}  // namespace
}  // namespace perimeter::curve
