// SPDX-License-Identifier: MIT
#include "perimeter/curve/curve.hpp"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstdint>
#include <memory>
#include <random>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/expression_function.hpp"

namespace perimeter::curve {
namespace {

// Paper preset at q = (1, 2, 3), a = 0.3, b = 0.03, c = 0.3, d = -0.5, e = 1:
// alpha1 = 0.3 - 0.03*4 + 0.3*16 - 1 = 3.98
// d/dx = 4*0.3*1 - 2*0.03*1*4 = 0.96; d/dy = -2*0.03*1*2 + 4*0.3*8 = 9.48
// alpha2 = z - d(x^2 + y^2) + e = 3 + 2.5 + 1 = 6.5; grad = (-2dx, -2dy, 1) = (1, 2, 1)
// t = (0.96, 9.48, 0) x (1, 2, 1) = (9.48, -0.96, 0.96*2 - 9.48) = (9.48, -0.96, -7.56)
// eval_grad_batch (the engine's pass 1) gives eval_grad's bits for every
// kind of function: the presets, scaled ones, polynomial expressions (their
// blocked fast path) and tapes; batch sizes around the polynomial's block.
TEST(PlanarFunction, BatchGivesTheBitsOfOneByOne) {
  const Curve paper = make_paper_curve();
  const Curve scaled = scale_curve(paper, 1318.2);
  const std::vector<std::shared_ptr<const PlanarFunction>> functions = {
      paper.alpha1_ptr(), paper.phi_ptr(), scaled.alpha1_ptr(), scaled.phi_ptr(),
      make_expression_function("0.3*x^4 - 0.03*x^2*y^2 + 0.3*y^4 - 1"),
      make_expression_function("x^16*y - 3*y^16 + 2*x*y^3 - 7"),
      make_expression_function("x^2/4 + y^2/2 - 2 + 0.1*sin(x*y)"),
      make_expression_function("exp(-((x-1)^2 + y^2)) - 0.5*tanh(y) + atan2(y, x)"),
      scale_curve(Curve(make_expression_function("x^2 + y^2 - 1"), make_expression_function("0.2*x"), 1.0), 7.5)
          .alpha1_ptr()};
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> U(-4.0, 4.0);
  std::vector<double> x(PlanarFunction::kBatch), y(x.size()), v(x.size()), dx(x.size()), dy(x.size());
  for (const auto& f : functions) {
    for (const std::size_t n : {std::size_t{1}, std::size_t{31}, std::size_t{32}, std::size_t{33}, PlanarFunction::kBatch}) {
      for (std::size_t k = 0; k < n; ++k) {
        x[k] = U(rng);
        y[k] = U(rng);
      }
      x[0] = 0.0;  // signs of zero and an overflow to inf
      if (n > 2) x[2] = 1e200;
      f->eval_grad_batch(n, x.data(), y.data(), v.data(), dx.data(), dy.data());
      for (std::size_t k = 0; k < n; ++k) {
        const PlanarGrad g = f->eval_grad(x[k], y[k]);
        const auto same = [](double a, double b) {
          return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b) || (std::isnan(a) && std::isnan(b));
        };
        ASSERT_TRUE(same(g.value, v[k]) && same(g.dx, dx[k]) && same(g.dy, dy[k]))
            << f->to_expression() << " n " << n << " point " << k << ": " << g.value << " " << v[k];
      }
    }
  }
}

TEST(PaperCurve, ValuesByHand) {
  const Curve c = make_paper_curve();
  const CurveSample s = c.evaluate(Vec3(1, 2, 3));
  EXPECT_NEAR(s.alpha1, 3.98, 1e-14);
  EXPECT_NEAR(s.grad_alpha1.x(), 0.96, 1e-14);
  EXPECT_NEAR(s.grad_alpha1.y(), 9.48, 1e-14);
  EXPECT_EQ(s.grad_alpha1.z(), 0.0);
  EXPECT_NEAR(s.alpha2, 6.5, 1e-14);
  EXPECT_NEAR((s.grad_alpha2 - Vec3(1, 2, 1)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((s.tangent - Vec3(9.48, -0.96, -7.56)).norm(), 0.0, 1e-13);
  EXPECT_NEAR(c.lyapunov(Vec3(1, 2, 3)), 3.98 * 3.98 + 6.5 * 6.5, 1e-12);
}

TEST(PaperCurve, GammaPointsSatisfyBothEquations) {
  // On the x axis, alpha1 = 0.3 x^4 - 1 = 0 at x = (1/0.3)^(1/4); alpha2 = 0 at
  // z = d x^2 - e.
  const double x = std::pow(1.0 / 0.3, 0.25);
  const CurveSample s = make_paper_curve().evaluate(Vec3(x, 0, -0.5 * x * x - 1.0));
  EXPECT_NEAR(s.alpha1, 0.0, 1e-15);
  EXPECT_NEAR(s.alpha2, 0.0, 1e-15);
}

TEST(PaperCurve, OverriddenParameters) {
  PaperCurveParams p;
  p.a = 1;
  p.b = 0;
  p.c = 1;
  p.d = 0;
  p.e = 0;
  // alpha1 = x^4 + y^4 - 1, alpha2 = z.
  const CurveSample s = make_paper_curve(p).evaluate(Vec3(1, 1, 0.25));
  EXPECT_DOUBLE_EQ(s.alpha1, 1.0);
  EXPECT_DOUBLE_EQ(s.alpha2, 0.25);
  p.a = std::nan("");
  EXPECT_THROW(make_paper_curve(p), InputError);
}

// The exact Hessian against central differences of the exact gradient.
TEST(PaperCurve, HessianMatchesDifferencesOfGradient) {
  const Curve c = make_paper_curve();
  std::mt19937_64 rng(1);
  std::uniform_real_distribution<double> U(-3, 3);
  const double h = 1e-6;
  for (int k = 0; k < 500; ++k) {
    const double x = U(rng), y = U(rng);
    for (const PlanarFunction* f : {&c.alpha1(), &c.phi()}) {
      const PlanarHessian H = f->eval_hessian(x, y);
      const PlanarGrad gx1 = f->eval_grad(x + h, y), gx0 = f->eval_grad(x - h, y);
      const PlanarGrad gy1 = f->eval_grad(x, y + h), gy0 = f->eval_grad(x, y - h);
      const double tol = 1e-6 * (1 + std::abs(H.dxx) + std::abs(H.dyy));
      EXPECT_NEAR(H.dxx, (gx1.dx - gx0.dx) / (2 * h), tol);
      EXPECT_NEAR(H.dxy, (gy1.dx - gy0.dx) / (2 * h), tol);
      EXPECT_NEAR(H.dyy, (gy1.dy - gy0.dy) / (2 * h), tol);
      EXPECT_EQ(H.value, f->eval_grad(x, y).value);
    }
  }
}

TEST(Curve, RejectsZeroOrNonFiniteSigma) {
  const auto a1 = make_expression_function("x^2 + y^2 - 1");
  const auto phi = make_expression_function("0");
  EXPECT_THROW(Curve(a1, phi, 0.0), InputError);
  EXPECT_THROW(Curve(a1, phi, INFINITY), InputError);
  EXPECT_THROW(Curve(nullptr, phi, 1.0), InputError);
}

}  // namespace
}  // namespace perimeter::curve
