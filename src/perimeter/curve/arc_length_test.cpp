// SPDX-License-Identifier: MIT
#include "perimeter/curve/arc_length.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>

#include "perimeter/core/error.hpp"
#include "perimeter/core/random.hpp"
#include "perimeter/curve/expression_function.hpp"

namespace perimeter::curve {
namespace {

constexpr double kPi = std::numbers::pi;

Curve expression_curve(const char* alpha1, const char* phi, double sigma = 1.0) {
  return Curve(make_expression_function(alpha1), make_expression_function(phi), sigma);
}

// Perimeter of the ellipse of semi-axes a, b by the trapezoidal rule on
// L = int_0^{2 pi} sqrt(a^2 sin^2 u + b^2 cos^2 u) du: for a smooth periodic
// integrand it converges geometrically (4096 nodes: exact to rounding).
double ellipse_perimeter_quadrature(double a, double b) {
  constexpr int n = 4096;
  double sum = 0.0;
  for (int k = 0; k < n; ++k) {
    const double u = 2.0 * kPi * k / n;
    sum += std::sqrt(a * a * std::sin(u) * std::sin(u) + b * b * std::cos(u) * std::cos(u));
  }
  return sum * 2.0 * kPi / n;
}

// Ramanujan's second approximation, relative error ~3 h^5 / 2^17 (h = 0.04
// for 3 x 2: ~1e-12).
double ellipse_perimeter_ramanujan(double a, double b) {
  const double h = (a - b) * (a - b) / ((a + b) * (a + b));
  return kPi * (a + b) * (1.0 + 3.0 * h / (10.0 + std::sqrt(4.0 - 3.0 * h)));
}

TEST(ArcLength, CircleHasLengthTwoPiRAndPhaseRTimesAngle) {
  // Given the circle x^2 + y^2 = 4 at z = 1 (alpha2 = z - 1). The circulation
  // t = grad alpha1 x grad alpha2 = (2x, 2y, 0) x (0, 0, 1) = (2y, -2x, 0) is
  // clockwise seen from +z, so s grows as the angle decreases:
  // s(theta) = r (theta_0 - theta) mod 2 pi r, theta_0 the angle of p_0.
  const double r = 2.0;
  const Curve c = expression_curve("x^2 + y^2 - 4", "1");
  const ArcLength arc = ArcLength::of_curve(c);
  EXPECT_NEAR(arc.length(), 2.0 * kPi * r, 1e-6 * 2.0 * kPi * r);
  const Vec3 p0 = arc.points().front();
  const double theta0 = std::atan2(p0.y(), p0.x());
  // The polyline's chords subtend beta <= h / (2 r) (h = max_segment()), so a
  // point d off the circle has its chord foot within d beta of the radial
  // crossing: s is exact (~1e-9) on the curve and within d h / r off it.
  const double h = arc.max_segment();
  random::Stream rng(7);
  for (int k = 0; k < 200; ++k) {
    const double theta = rng.uniform(-kPi, kPi);
    const double rho = k < 50 ? r : rng.uniform(1.4, 2.6);
    const Vec3 q(rho * std::cos(theta), rho * std::sin(theta), k < 50 ? 1.0 : rng.uniform(0.4, 1.6));
    const ArcLength::Projection p = arc.project(q);
    double expected = std::fmod(r * (theta0 - theta), 2.0 * kPi * r);
    if (expected < 0) expected += 2.0 * kPi * r;
    // s of the same point, either side of the seam at p_0 (the inscribed
    // polyline is shorter than the circle by ~h^2 / (24 r^2) relative: s
    // compared as the same fraction of each length)
    const double ds = std::remainder(p.s - expected * arc.length() / (2.0 * kPi * r), arc.length());
    EXPECT_NEAR(ds, 0.0, 1e-7 + std::abs(rho - r) * h / r) << "theta " << theta << " rho " << rho;
    EXPECT_GE(p.s, 0.0);
    EXPECT_LT(p.s, arc.length());
    // distance to the circle, sqrt((rho - r)^2 + (z - 1)^2), less the sagitta h^2 / (8 r) at most
    EXPECT_NEAR(p.distance, std::hypot(rho - r, q.z() - 1.0), h * h / (8 * r) + 1e-12);
    const Vec3 on = arc.point_at(expected);
    EXPECT_NEAR((on - Vec3(r * std::cos(theta), r * std::sin(theta), 1.0)).norm(), 0.0, h * h / (8 * r) + 1e-6);
  }
}

TEST(ArcLength, EllipseLengthMatchesQuadratureAndRamanujan) {
  // Given the 6 x 4 m ellipse x^2/9 + y^2/4 = 1 at z = 0
  const Curve c = expression_curve("x^2/9 + y^2/4 - 1", "0");
  const double exact = ellipse_perimeter_quadrature(3.0, 2.0);
  EXPECT_NEAR(exact, ellipse_perimeter_ramanujan(3.0, 2.0), 1e-9);  // the two oracles agree
  // Then its traced length is Gamma's to 1e-6 relative, in the located box
  // and in a box given by hand
  EXPECT_NEAR(ArcLength::of_curve(c).length(), exact, 1e-6 * exact);
  GammaSamplingParams p;
  p.box = {-4, 4, -3, 3};
  EXPECT_NEAR(ArcLength::of_curve(c, p).length(), exact, 1e-6 * exact);
}

TEST(ArcLength, TiltedCircleIsAnEllipseIn3D) {
  // alpha1 = x^2 + y^2 - 4, alpha2 = z - 0.5 x: the plane z = x / 2 cuts the
  // cylinder in an ellipse of semi-axes 2 sqrt(1 + 1/4) (along x) and 2.
  const Curve c = expression_curve("x^2 + y^2 - 4", "0.5*x");
  const double exact = ellipse_perimeter_quadrature(2.0 * std::sqrt(1.25), 2.0);
  EXPECT_NEAR(ArcLength::of_curve(c).length(), exact, 1e-6 * exact);
}

TEST(ArcLength, PaperCurveLengthAndScaling) {
  // The paper's curve (Sec. 5.3) is 10.2414 m long (README); scale_curve(s)
  // multiplies every length by s.
  const Curve c = make_paper_curve();
  const double L = ArcLength::of_curve(c).length();
  EXPECT_NEAR(L, 10.2414, 5e-5);
  EXPECT_NEAR(ArcLength::of_curve(scale_curve(c, 1000.0)).length(), 1000.0 * L, 1e-5 * 1000.0 * L);
}

TEST(ArcLength, GridProjectionEqualsTheExhaustiveSearch) {
  // Invariant: project() (grid, ring search) finds the same closest segment as
  // visiting every segment (project_near with window >= L / 2), near the
  // curve, far inside it and far outside its bounding box.
  const Curve c = make_paper_curve();
  const ArcLength arc = ArcLength::of_curve(c);
  EXPECT_GT(arc.segments(), 1000u);
  random::Stream rng(3);
  for (int k = 0; k < 600; ++k) {
    const double span = k < 400 ? 2.0 : 40.0;
    const Vec3 q(rng.uniform(-span, span), rng.uniform(-span, span), rng.uniform(-span, span));
    const ArcLength::Projection g = arc.project(q);
    const ArcLength::Projection b = arc.project_near(q, 0.0, arc.length());
    EXPECT_EQ(g.distance, b.distance) << q.transpose();
    EXPECT_EQ(g.s, b.s) << q.transpose();
  }
}

TEST(ArcLength, ProjectNearFollowsAPaperRunMonotonically) {
  // Given a robot flown along the paper's curve by the circulation term of
  // eq. (4) alone: q <- onto Gamma(q + v dt t / |t|), for 2.5 laps
  const Curve c = make_paper_curve();
  const ArcLength arc = ArcLength::of_curve(c);
  Vec3 q = arc.point_at(1.0);
  ArcLength::Projection prev = arc.project(q);
  const double step = 0.2 * 0.02;
  double travelled = 0.0, flown = 0.0;
  const int steps = static_cast<int>(2.5 * arc.length() / step);
  for (int k = 0; k < steps; ++k) {
    const CurveSample s = c.evaluate(q);
    const Vec3 from = q;
    q += step * s.tangent.normalized();
    ASSERT_TRUE(move_onto_gamma(c, q));
    flown += (q - from).norm();
    // Then the windowed projection (window 4 steps + the sagitta) is the exhaustive one,
    const ArcLength::Projection p = arc.project_near(q, prev.s, 4.0 * step);
    const ArcLength::Projection full = arc.project(q);
    ASSERT_EQ(p.s, full.s) << "step " << k;
    ASSERT_LT(p.distance, 1e-6);
    // s advances every step by about the step (monotone along t, through the seam),
    const double ds = arc.ahead(prev.s, p.s);
    ASSERT_GT(ds, 0.5 * step) << "step " << k;
    ASSERT_LT(ds, 1.5 * step) << "step " << k;
    travelled += ds;
    prev = p;
  }
  // and the phase travelled is the path flown (its chords, each shorter than
  // its arc by ~step^3 kappa^2 / 24: 1e-6 relative here).
  EXPECT_NEAR(travelled, flown, 1e-6 * flown);
}

TEST(ArcLength, ProjectNearGivesTheSameBitsWhateverTheSegmentHint) {
  // The hint only saves the binary search: the right segment, a wrong one,
  // its neighbours and an out-of-range one all give project_near's answer
  // without a hint, at random points, phases (the seam, L's neighbours and
  // arc()'s own knots included) and windows.
  const Curve c = make_paper_curve();
  const ArcLength arc = ArcLength::of_curve(c);
  const std::size_t m = arc.segments();
  const double L = arc.length();
  random::Stream rng(11);
  for (int k = 0; k < 3000; ++k) {
    const Vec3 q(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0), rng.uniform(-1.0, 1.0));
    double s = rng.uniform(0.0, L);
    if (k % 5 == 1) s = arc.arc()[static_cast<std::size_t>(rng.uniform(0.0, 1.0) * static_cast<double>(m)) % m];
    if (k % 5 == 2) s = std::nextafter(L, 0.0);
    if (k % 5 == 3) s = rng.uniform(-3.0 * L, 3.0 * L);
    const double window = k % 2 ? rng.uniform(0.0, 0.05) : rng.uniform(0.0, 0.6 * L);
    const ArcLength::Projection want = arc.project_near(q, s, window);
    const std::size_t right = arc.project_near(q, s, 0.0).segment;  // not necessarily s's segment: a guess
    for (const std::size_t hint : {right, right + 1, right == 0 ? m - 1 : right - 1, std::size_t{0}, m - 1, m, m + 7,
                                   static_cast<std::size_t>(rng.uniform(0.0, static_cast<double>(m)))}) {
      const ArcLength::Projection got = arc.project_near(q, s, window, hint);
      ASSERT_EQ(got.s, want.s) << k;
      ASSERT_EQ(got.distance, want.distance) << k;
      ASSERT_EQ(got.segment, want.segment) << k;
      ASSERT_EQ(got.at_window_edge, want.at_window_edge) << k;
    }
  }
}

TEST(ArcLength, ProjectNearShortIsProjectNearWhereItAnswers) {
  // project_near_short, the inlined common case, either declines or gives
  // project_near's result bit for bit: at points near Gamma and far off it,
  // phases anywhere (the seam, the knots, the last segment), windows from 0
  // to beyond two segments, right and wrong hints, non-finite inputs. A
  // robot moving little along Gamma (within 5 % of a segment, a window as
  // small) must mostly be answered: declined only within 5 % of its
  // segment's ends, or moved out of it (else the fast path is never taken).
  const Curve c = make_paper_curve();
  const ArcLength arc = ArcLength::of_curve(c);
  const std::size_t m = arc.segments();
  const double L = arc.length(), h = arc.mean_segment();
  random::Stream rng(29);
  std::size_t near_cases = 0, near_answered = 0;
  for (int k = 0; k < 20000; ++k) {
    double s = rng.uniform(0.0, L);
    if (k % 7 == 1) s = arc.arc()[static_cast<std::size_t>(rng.uniform(0.0, 1.0) * static_cast<double>(m)) % m];
    if (k % 7 == 2) s = std::nextafter(L, 0.0);
    if (k % 7 == 3) s = rng.uniform(0.0, 1e-9);
    const bool near = k % 4 != 0;
    Vec3 q(rng.uniform(-2.0, 2.0), rng.uniform(-2.0, 2.0), rng.uniform(-1.0, 1.0));
    if (near) {  // up to 5 cm off Gamma across it, and a little along it
      const double s1 = s + rng.uniform(-0.05, 0.05) * (k % 3 == 0 ? h : 10.0 * h);
      const Vec3 tangent = (arc.point_at(s1 + 0.5 * h) - arc.point_at(s1 - 0.5 * h)).normalized();
      Vec3 off(rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
      off -= off.dot(tangent) * tangent;
      q = arc.point_at(s1) + 0.05 * rng.uniform(0.0, 1.0) * off;
    }
    const double window = k % 3 == 0 ? rng.uniform(0.0, 0.05 * h) : rng.uniform(0.0, 2.5 * h);
    const std::size_t right = arc.project_near(q, s, 0.0).segment;
    for (const std::size_t hint : {right, right + 1, right == 0 ? m - 1 : right - 1, m}) {
      // project_near without a hint: the search itself (no shortcut taken).
      const ArcLength::Projection want = arc.project_near(q, s, window);
      ArcLength::Projection got;
      got.segment = 12345;
      const bool answered = arc.project_near_short(q, s, window, hint, got);
      if (near && hint == right && k % 3 == 0) {
        ++near_cases;
        near_answered += answered;
      }
      if (!answered) {
        ASSERT_EQ(got.segment, 12345u) << k;  // untouched
        continue;
      }
      ASSERT_EQ(got.s, want.s) << k;
      ASSERT_EQ(got.distance, want.distance) << k;
      ASSERT_EQ(got.segment, want.segment) << k;
      ASSERT_EQ(got.point, want.point) << k;
      ASSERT_EQ(got.at_window_edge, want.at_window_edge) << k;
      ASSERT_FALSE(got.at_window_edge) << k;
    }
  }
  EXPECT_GT(near_answered, near_cases * 7 / 10) << near_answered << " of " << near_cases;
  ArcLength::Projection out;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_FALSE(arc.project_near_short(Vec3(nan, 0, 0), 0.5, 0.01, 0, out));
  EXPECT_FALSE(arc.project_near_short(arc.point_at(0.5), nan, 0.01, 0, out));
  EXPECT_FALSE(arc.project_near_short(arc.point_at(0.5), 0.5, nan, 0, out));
  EXPECT_FALSE(arc.project_near_short(arc.point_at(0.5), 0.5, L, 0, out));  // a window of half the loop: all
  EXPECT_FALSE(arc.project_near_short(arc.point_at(0.5), -0.1, 0.01, 0, out));
}

TEST(ArcLength, AheadAndWrapAreModuloL) {
  const Curve c = expression_curve("x^2 + y^2 - 1", "0");
  const ArcLength arc = ArcLength::of_curve(c);
  const double L = arc.length();
  EXPECT_DOUBLE_EQ(arc.ahead(1.0, 2.0), 1.0);
  EXPECT_NEAR(arc.ahead(2.0, 1.0), L - 1.0, 1e-12);
  EXPECT_EQ(arc.ahead(3.0, 3.0), 0.0);
  EXPECT_NEAR(arc.ahead(-0.5, 0.5 + 3 * L), 1.0, 1e-12);
  EXPECT_NEAR(arc.wrap(-0.25), L - 0.25, 1e-12);
  EXPECT_EQ(arc.wrap(std::numeric_limits<double>::quiet_NaN()), 0.0);
  EXPECT_LT(arc.wrap(-1e-300), L);
  // [0, L) is returned as it is (fmod's value there), the ends included.
  EXPECT_EQ(arc.wrap(0.0), 0.0);
  EXPECT_EQ(arc.wrap(std::nextafter(L, 0.0)), std::nextafter(L, 0.0));
  EXPECT_EQ(arc.wrap(L), 0.0);
  EXPECT_EQ(arc.wrap(-0.0), 0.0);
  EXPECT_EQ(arc.point_at(L), arc.point_at(0.0));
  // a non-finite query is far from the curve, never NaN
  const ArcLength::Projection p = arc.project(Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0));
  EXPECT_TRUE(std::isinf(p.distance));
  EXPECT_EQ(p.s, 0.0);
}

TEST(ArcLength, RejectsOpenShortOrMissingLoops) {
  GammaLoop open;
  open.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0)};
  open.closed = false;
  EXPECT_THROW(ArcLength{open}, InputError);
  GammaLoop two;
  two.points = {Vec3(0, 0, 0), Vec3(1, 0, 0)};
  EXPECT_THROW(ArcLength{two}, InputError);
  GammaLoop nan = open;
  nan.closed = true;
  nan.points[1].x() = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(ArcLength{nan}, InputError);
  // a square: L = 4, s of (1, 0.5) = 1.5
  GammaLoop square;
  square.points = {Vec3(0, 0, 0), Vec3(1, 0, 0), Vec3(1, 1, 0), Vec3(0, 1, 0)};
  const ArcLength sq(square);
  EXPECT_DOUBLE_EQ(sq.length(), 4.0);
  EXPECT_DOUBLE_EQ(sq.project(Vec3(1.2, 0.5, 0)).s, 1.5);
  EXPECT_DOUBLE_EQ(sq.project(Vec3(1.2, 0.5, 0)).distance, 0.2);
  // no closed loop in the box (the unit circle is outside [2, 3]^2)
  const Curve c = expression_curve("x^2 + y^2 - 1", "0");
  GammaSamplingParams p;
  p.box = {2, 3, 2, 3};
  EXPECT_THROW(ArcLength::of_curve(c, p), InputError);
}

}  // namespace
}  // namespace perimeter::curve
