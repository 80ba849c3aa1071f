// SPDX-License-Identifier: MIT
// Scaled curves and the large-team layouts (on_curve, cloud), against
// hand-derived values: circles, where arc length and chords are known.
#include "perimeter/io/team_layout.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/expression_function.hpp"
#include "perimeter/io/scenario.hpp"

namespace perimeter::io {
namespace {

using curve::make_expression_function;

// A circle of radius r in the plane z = h: alpha1 = (x^2 + y^2) / r^2 - 1, Phi = h.
curve::Curve circle(double r, double h) {
  std::ostringstream a, p;
  a.precision(17);
  p.precision(17);
  a << "(x^2 + y^2) / " << r * r << " - 1";
  p << h;
  return curve::Curve(make_expression_function(a.str()), make_expression_function(p.str()), 1.0);
}

TEST(ScaleCurve, ChainRuleByHand) {
  // The paper curve scaled by s is s times the paper preset with a/s^4,
  // b/s^4, c/s^4, d/s and e s (alpha1 scaled by s too): alpha1 and alpha2
  // agree, gradients exactly chained.
  const double s = 3.7;
  const curve::Curve base = curve::make_paper_curve();
  const curve::Curve scaled = curve::scale_curve(base, s);
  curve::PaperCurveParams p;
  const double s4 = s * s * s * s;
  p.a /= s4;
  p.b /= s4;
  p.c /= s4;
  p.d /= s;
  p.e *= s;
  const curve::Curve hand = curve::make_paper_curve(p);
  for (const Vec3 q : {Vec3(1.0, 2.0, -3.0), Vec3(-5.5, 0.25, 4.0), Vec3(7.0, -6.0, 0.5)}) {
    const auto a = scaled.evaluate(q), b = hand.evaluate(q);
    EXPECT_NEAR(a.alpha1, s * b.alpha1, 1e-13 * (1 + std::abs(s * b.alpha1)));
    EXPECT_NEAR(a.alpha2, b.alpha2, 1e-13 * (1 + std::abs(b.alpha2)));
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(a.grad_alpha1[k], s * b.grad_alpha1[k], 1e-13 * (1 + s * b.grad_alpha1.norm()));
      EXPECT_NEAR(a.grad_alpha2[k], b.grad_alpha2[k], 1e-13 * (1 + b.grad_alpha2.norm()));
    }
    const auto h1 = scaled.alpha1().eval_hessian(q.x(), q.y()), h2 = hand.alpha1().eval_hessian(q.x(), q.y());
    EXPECT_NEAR(h1.dxx, s * h2.dxx, 1e-13);
    EXPECT_NEAR(h1.dxy, s * h2.dxy, 1e-13);
    EXPECT_NEAR(h1.dyy, s * h2.dyy, 1e-13);
    // s Gamma: q on the scaled curve iff q / s on the original; both
    // functions are 1-homogeneous.
    const auto o = base.evaluate(q / s);
    EXPECT_NEAR(a.alpha1, s * o.alpha1, 1e-12 * (1 + std::abs(s * o.alpha1)));
    EXPECT_NEAR(a.alpha2, s * o.alpha2, 1e-12 * (1 + std::abs(s * o.alpha2)));
    // The field at s q is the original's at q: same gradients, same tangent.
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(a.grad_alpha1[k], o.grad_alpha1[k], 1e-13 * (1 + o.grad_alpha1.norm()));
      EXPECT_NEAR(a.grad_alpha2[k], o.grad_alpha2[k], 1e-13 * (1 + o.grad_alpha2.norm()));
      EXPECT_NEAR(a.tangent[k], o.tangent[k], 1e-13 * (1 + o.tangent.norm()));
    }
  }
  // The textual form parses back to the same function.
  const auto back = make_expression_function(scaled.alpha1().to_expression());
  const auto backp = make_expression_function(scaled.phi().to_expression());
  EXPECT_NEAR(back->eval_grad(2.0, -1.0).value, scaled.alpha1().eval_grad(2.0, -1.0).value, 1e-14);
  EXPECT_NEAR(backp->eval_grad(2.0, -1.0).dx, scaled.phi().eval_grad(2.0, -1.0).dx, 1e-14);
  EXPECT_THROW(curve::scale_curve(base, 0.0), InputError);
  EXPECT_THROW(curve::scale_curve(base, -1.0), InputError);
  EXPECT_THROW(curve::scale_curve(base, std::nan("")), InputError);
}

TEST(TraceLongestLoop, CircleLengthAnyScale) {
  for (const double r : {0.3, 3.0, 2500.0, 4.0e6}) {
    const curve::ArcLength loop = trace_longest_loop(circle(r, -1.0), nullptr);
    EXPECT_NEAR(loop.length(), 2.0 * std::numbers::pi * r, 2e-6 * r) << r;
    for (const Vec3& p : loop.points()) {
      EXPECT_NEAR(p.head<2>().norm(), r, 1e-9 * r);
      EXPECT_NEAR(p.z(), -1.0, 1e-12);
    }
  }
  const curve::SamplingBox off{10.0, 20.0, 10.0, 20.0};
  try {
    trace_longest_loop(circle(1.0, 0.0), &off);
    FAIL() << "expected a LayoutError";
  } catch (const LayoutError& e) {
    EXPECT_EQ(e.key(), "box");
  }
}

TEST(PlaceOnCurve, EvenChordsOnACircle) {
  const double r = 50.0;
  const curve::Curve c = circle(r, 2.0);
  const curve::ArcLength loop = trace_longest_loop(c, nullptr);
  OnCurveLayout o;
  o.count = 200;
  o.min_separation = 1.3;
  const auto pts = place_on_curve(c, loop, o);
  ASSERT_EQ(pts.size(), 200u);
  const double chord = 2.0 * r * std::sin(std::numbers::pi / 200.0);
  for (std::size_t k = 0; k < pts.size(); ++k) {
    const auto s = c.evaluate(pts[k]);
    EXPECT_LE(std::abs(s.alpha1), 1e-12);  // projected onto Gamma
    EXPECT_NEAR(s.alpha2, 0.0, 1e-12);
    EXPECT_NEAR((pts[(k + 1) % pts.size()] - pts[k]).norm(), chord, 1e-5 * chord);
  }
  // Too many robots for the circle: named, with the length and a scale.
  o.count = 300;  // 2 pi 50 / 300 = 1.047 m < 1.3 m
  try {
    place_on_curve(c, loop, o);
    FAIL() << "expected a LayoutError";
  } catch (const LayoutError& e) {
    EXPECT_EQ(e.key(), "count");
    EXPECT_NE(std::string(e.what()).find("curve.scale >= 1.24"), std::string::npos) << e.what();
  }
}

TEST(PlaceOnCurve, JitterStaysWithinItsBall) {
  const curve::Curve c = circle(40.0, 0.0);
  const curve::ArcLength loop = trace_longest_loop(c, nullptr);
  OnCurveLayout o;
  o.count = 100;
  o.jitter = 0.2;
  o.seed = 7;
  o.min_separation = 1.3;
  const auto a = place_on_curve(c, loop, o);
  o.jitter = 0.0;
  const auto b = place_on_curve(c, loop, o);
  double moved = 0.0;
  for (std::size_t k = 0; k < a.size(); ++k) {
    EXPECT_LE((a[k] - b[k]).norm(), 0.2 + 1e-12);
    moved = std::max(moved, (a[k] - b[k]).norm());
  }
  EXPECT_GT(moved, 0.1);
  o.jitter = 0.2;
  EXPECT_EQ(place_on_curve(c, loop, o), a);  // same seed, same bytes
}

TEST(PlaceCloud, InsideTheTubeAndApart) {
  const double r = 30.0, tube = 1.0, sep = 0.61;
  const curve::ArcLength loop = trace_longest_loop(circle(r, -1.0), nullptr);
  CloudLayout o;
  o.count = 500;
  o.radius = tube;
  o.min_separation = sep;
  o.seed = 3;
  const auto pts = place_cloud(loop, o);
  ASSERT_EQ(pts.size(), 500u);
  for (const Vec3& p : pts) {
    // Distance to the circle: sqrt((rho - r)^2 + (z - h)^2); the polyline's
    // chords lie inside the circle by at most r (1 - cos(pi / M)).
    const double rho = p.head<2>().norm();
    EXPECT_LE(std::hypot(rho - r, p.z() + 1.0), tube + 1e-3);
  }
  EXPECT_GT(closest_pair(pts, sep).distance, sep);
  EXPECT_EQ(place_cloud(loop, o), pts);
  o.count = 100000;  // does not fit in the tube
  EXPECT_THROW(place_cloud(loop, o), LayoutError);
}

TEST(ClosestPair, ByHand) {
  const std::vector<Vec3> p{{0, 0, 0}, {5, 0, 0}, {5, 0.7, 0}, {-3, 0, 0}};
  const ClosestPair c = closest_pair(p, 1.0);
  EXPECT_DOUBLE_EQ(c.distance, 0.7);
  EXPECT_EQ(std::min(c.i, c.j), 1u);
  EXPECT_EQ(std::max(c.i, c.j), 2u);
}

TEST(ScenarioLayouts, OnCurveAndCloudFromYaml) {
  const std::string head =
      "curve: {preset: paper, scale: 20}\nteam:\n  augmented_radius: 0.61\n  epsilon: 0.1\n";
  const Scenario a = parse_scenario(head + "  generate: {layout: on_curve, count: 100}\n", "a.yaml");
  ASSERT_EQ(a.robots.size(), 100u);
  for (const auto& r : a.robots) {  // on Gamma: Newton's distance |alpha1| / |grad alpha1| at rounding level
    const auto cs = a.curve.evaluate(r.position);
    EXPECT_LE(std::abs(cs.alpha1) / cs.grad_alpha1.norm(), 1e-12 * (1.0 + r.position.head<2>().norm()));
    EXPECT_LE(std::abs(cs.alpha2), 1e-12 * (1.0 + r.position.norm()));
  }
  const Scenario b = parse_scenario(head + "  generate: {layout: cloud, count: 300, radius: 1.5, seed: 2}\n", "b.yaml");
  ASSERT_EQ(b.robots.size(), 300u);
  // The resolved scenario repeats the scale and the robots.
  const Scenario back = parse_scenario(to_yaml(a), "resolved.yaml");
  EXPECT_EQ(back.curve_spec.scale, 20.0);
  EXPECT_EQ(back.robots.size(), 100u);
  EXPECT_EQ(back.robots[17].position, a.robots[17].position);
  const auto bad = [&](const std::string& gen, const std::string& needle) {
    try {
      parse_scenario(head + gen, "bad.yaml");
      ADD_FAILURE() << "accepted: " << gen;
    } catch (const InputError& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
    }
  };
  bad("  generate: {layout: on_curve, count: 10000}\n", "team.generate.count");
  bad("  generate: {layout: on_curve, count: 10, center: [0, 0, 0]}\n", "team.generate.center");
  bad("  generate: {layout: on_curve, count: 10, radius: 2}\n", "team.generate.radius");
  bad("  generate: {layout: on_curve, count: 10, phase: 1.5}\n", "team.generate.phase");
  bad("  generate: {layout: on_curve, count: 10, box: [1, 2, 3]}\n", "team.generate.box");
  bad("  generate: {layout: on_curve, count: 10, box: [100, 200, 100, 200]}\n", "no closed piece");
  bad("  generate: {layout: cloud, count: 10}\n", "team.generate.radius");
  bad("  generate: {layout: cloud, count: 100000, radius: 0.5}\n", "could not place");
  try {
    parse_scenario("curve: {preset: paper, scale: 0}\nteam: {augmented_radius: 0.61, robots: [{position: [2, 0, 0]}]}\n",
                   "s.yaml");
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("curve.scale"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace perimeter::io
