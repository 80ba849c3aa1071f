// SPDX-License-Identifier: MIT
#include "perimeter/curve/curve_sampling.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/expression_function.hpp"

namespace perimeter::curve {
namespace {

Curve expression_curve(const char* alpha1, const char* phi, double sigma) {
  return Curve(make_expression_function(alpha1), make_expression_function(phi), sigma);
}

// Invariants every sampled loop must satisfy: on Gamma, consecutive points
// close (no jump across the box), ordered along t.
void expect_on_gamma_and_ordered(const Curve& c, const GammaLoop& loop, double max_step) {
  ASSERT_GE(loop.points.size(), 8u);
  const std::size_t n = loop.points.size();
  const std::size_t segments = loop.closed ? n : n - 1;
  for (std::size_t k = 0; k < n; ++k) {
    const CurveSample s = c.evaluate(loop.points[k]);
    EXPECT_LT(std::abs(s.alpha1), 1e-9) << "point " << k;
    EXPECT_LT(std::abs(s.alpha2), 1e-9) << "point " << k;
  }
  for (std::size_t k = 0; k < segments; ++k) {
    const Vec3& a = loop.points[k];
    const Vec3& b = loop.points[(k + 1) % n];
    const double step = (b - a).norm();
    EXPECT_GT(step, 0.0) << "segment " << k;
    EXPECT_LT(step, max_step) << "segment " << k;
    // Ordered along the circulation: each chord points along t.
    EXPECT_GT((b - a).dot(c.evaluate(a).tangent), 0.0) << "segment " << k;
  }
}

double length(const GammaLoop& loop) {
  double len = 0.0;
  const std::size_t n = loop.points.size();
  for (std::size_t k = 0; k + 1 < n; ++k) len += (loop.points[k + 1] - loop.points[k]).norm();
  if (loop.closed) len += (loop.points.front() - loop.points.back()).norm();
  return len;
}

TEST(SampleGamma, PaperCurveIsOneClosedOrderedLoop) {
  // Given the paper's curve (Sec. 5.3), whose xy trace lies in |x|, |y| <= 1.36
  const Curve c = make_paper_curve();
  GammaSamplingParams p;
  p.box = {-3, 3, -3, 3};
  p.cells = 150;  // h = 0.04
  // When it is sampled
  const auto loops = sample_gamma(c, p);
  // Then it is one closed loop through the axis crossings by hand:
  // alpha1(x, 0) = 0.3 x^4 - 1 = 0 -> x = (1/0.3)^(1/4), z = -0.5 x^2 - 1.
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_TRUE(loops[0].closed);
  expect_on_gamma_and_ordered(c, loops[0], 3 * 0.04);
  const double x0 = std::pow(1.0 / 0.3, 0.25);
  double best = 1e9;
  for (const Vec3& q : loops[0].points) best = std::min(best, (q - Vec3(x0, 0, -0.5 * x0 * x0 - 1)).norm());
  EXPECT_LT(best, 0.04);  // some sample within one cell of the hand point
}

TEST(SampleGamma, TiltedCircleHasTheEllipseLength) {
  // alpha1 = x^2 + y^2 - 1, phi = x, sigma = 2: Gamma is the unit circle
  // lifted to z = x / 2, an ellipse with semi-axes sqrt(1 + 1/4) and 1.
  // Its length by Ramanujan's formula (error ~1e-9 for this eccentricity).
  const Curve c = expression_curve("x^2 + y^2 - 1", "x", 2.0);
  GammaSamplingParams p;
  p.box = {-2, 2, -2, 2};
  p.cells = 400;  // h = 0.01
  const auto loops = sample_gamma(c, p);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_TRUE(loops[0].closed);
  expect_on_gamma_and_ordered(c, loops[0], 3 * 0.01);
  const double a = std::sqrt(1.25), b = 1.0;
  const double hh = (a - b) * (a - b) / ((a + b) * (a + b));
  const double ramanujan = std::numbers::pi * (a + b) * (1 + 3 * hh / (10 + std::sqrt(4 - 3 * hh)));
  // Chords of an arc of angle d shorten it by ~d^2/24: with d ~ 0.01 that is < 1e-5.
  EXPECT_NEAR(length(loops[0]), ramanujan, 1e-4);
  EXPECT_LT(length(loops[0]), ramanujan);  // inscribed polygon
  // t = grad a1 x grad a2 = (2x, 2y, 0) x (-1, 0, 2) = (4y, -4x, 2y): clockwise in xy.
  const Vec3& q0 = loops[0].points[0];
  const Vec3& q1 = loops[0].points[1];
  EXPECT_LT(q0.x() * q1.y() - q0.y() * q1.x(), 0.0);
}

TEST(SampleGamma, TwoComponentsGiveTwoLoops) {
  // Two unit circles centred at x = -2 and x = 2 (the product vanishes on each).
  const Curve c = expression_curve("((x-2)^2 + y^2 - 1) * ((x+2)^2 + y^2 - 1)", "0.1*y - 1", 1.0);
  GammaSamplingParams p;
  p.box = {-4, 4, -2, 2};
  p.cells = 200;
  const auto loops = sample_gamma(c, p);
  ASSERT_EQ(loops.size(), 2u);
  double cx[2];
  for (int k = 0; k < 2; ++k) {
    EXPECT_TRUE(loops[k].closed);
    expect_on_gamma_and_ordered(c, loops[k], 3 * 0.04);
    double sx = 0;
    for (const Vec3& q : loops[k].points) {
      EXPECT_NEAR(std::hypot(q.x() - (q.x() > 0 ? 2 : -2), q.y()), 1.0, 1e-9);
      sx += q.x();
    }
    cx[k] = sx / static_cast<double>(loops[k].points.size());
  }
  EXPECT_NEAR(std::abs(cx[0]), 2.0, 0.01);
  EXPECT_NEAR(cx[0] + cx[1], 0.0, 0.02);  // one on each side
}

TEST(SampleGamma, CurveLeavingTheBoxIsOpen) {
  // The unit circle in a box that cuts off its left half (x >= 0): one open
  // arc from (0, -1) to (0, 1) or back, ends on the box edge.
  const Curve c = expression_curve("x^2 + y^2 - 1", "0", 1.0);
  GammaSamplingParams p;
  p.box = {0.0, 2.0, -2.0, 2.0};
  p.cells = 200;
  const auto loops = sample_gamma(c, p);
  ASSERT_EQ(loops.size(), 1u);
  EXPECT_FALSE(loops[0].closed);
  expect_on_gamma_and_ordered(c, loops[0], 3 * 0.02);
  EXPECT_NEAR(std::abs(loops[0].points.front().y()), 1.0, 0.03);
  EXPECT_NEAR(loops[0].points.front().y(), -loops[0].points.back().y(), 0.03);
}

TEST(SampleGamma, NoCurveInTheBoxGivesNothing) {
  const Curve c = make_paper_curve();
  GammaSamplingParams p;
  p.box = {5, 6, 5, 6};  // alpha1 > 0 everywhere there
  EXPECT_TRUE(sample_gamma(c, p).empty());
}

TEST(SampleGamma, BadParametersAreInputErrors) {
  const Curve c = make_paper_curve();
  GammaSamplingParams p;
  p.box = {1, 1, -1, 1};
  EXPECT_THROW(sample_gamma(c, p), InputError);
  p.box = {-1, 1, -1, std::nan("")};
  EXPECT_THROW(sample_gamma(c, p), InputError);
  p = {};
  p.cells = 2;
  EXPECT_THROW(sample_gamma(c, p), InputError);
  p = {};
  p.tolerance = 0;
  EXPECT_THROW(sample_gamma(c, p), InputError);
}

TEST(SampleAlpha2Surface, HeightsArePhiOverSigma) {
  // Paper preset: Phi = d (x^2 + y^2) - e with d = -0.5, e = 1, sigma = 1.
  // Node (i=2, j=1) of a 3 x 2 grid over [-1, 1] x [0, 2] is (1, 2):
  // z = -0.5 * 5 - 1 = -3.5. Node (0, 0) is (-1, 0): z = -1.5.
  const HeightGrid g = sample_alpha2_surface(make_paper_curve(), {-1, 1, 0, 2}, 3, 2);
  ASSERT_EQ(g.z.size(), 6u);
  EXPECT_DOUBLE_EQ(g.z[1 * 3 + 2], -3.5);
  EXPECT_DOUBLE_EQ(g.z[0], -1.5);
  EXPECT_DOUBLE_EQ(g.z[1], -1.0);  // (0, 0)
  // sigma = 2, phi = x + y: z = (x + y) / 2 at (1, 2) = 1.5.
  const HeightGrid h = sample_alpha2_surface(expression_curve("x^2+y^2-1", "x + y", 2.0), {-1, 1, 0, 2}, 3, 2);
  EXPECT_DOUBLE_EQ(h.z[1 * 3 + 2], 1.5);
  EXPECT_THROW(sample_alpha2_surface(make_paper_curve(), {-1, 1, 0, 2}, 1, 2), InputError);
}

}  // namespace
}  // namespace perimeter::curve

namespace perimeter::curve {
namespace {

// Finite bounds whose width overflows (fuzz: -1e308 .. 1e308 made the grid
// spacing inf and the cell count NaN cast to int, UB) are refused like
// non-finite or reversed ones, by sample_gamma too.
TEST(SamplingBox, AnInfiniteWidthIsRefused) {
  EXPECT_THROW((SamplingBox{-1e308, 1e308, -3, 3}.validate()), InputError);
  EXPECT_THROW((SamplingBox{-3, 3, -1e308, 1e308}.validate()), InputError);
  EXPECT_NO_THROW((SamplingBox{-1e307, 1e307, -3, 3}.validate()));
  GammaSamplingParams p;
  p.box = SamplingBox{-1e308, 1e308, -3, 3};
  try {
    (void)sample_gamma(make_paper_curve(), p);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("too wide"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace perimeter::curve
