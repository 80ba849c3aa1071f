// SPDX-License-Identifier: MIT
// Oracles: curves whose level sets, critical points and lengths are known in
// closed form; curves built to break one assumption each.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <sstream>

#include "perimeter/analysis/check.hpp"
#include "perimeter/curve/expression_function.hpp"

namespace perimeter::analysis {
namespace {

io::Scenario load(const std::string& rel) { return io::load_scenario_file(std::string(PERIMETER_SOURCE_DIR) + "/" + rel); }

const Finding& finding(const CheckReport& r, const std::string& name) {
  for (const auto& f : r.findings)
    if (f.name == name) return f;
  static Finding none{"", "missing", Status::fail, "no such finding", {}};
  return none;
}

TEST(LevelSet, CircleIsOneClosedComponentOfLength2PiR) {
  // alpha1 = x^2 + y^2 - 4: the circle of radius 2, length 4 pi.
  const auto f = curve::make_expression_function("x^2 + y^2 - 4");
  const Grid g = sample_grid(*f, {-3.1, -3.05, 3.2, 3.0}, 200);
  const LevelSet ls = trace_level_set(*f, g);
  ASSERT_EQ(ls.components.size(), 1u);
  EXPECT_TRUE(ls.components[0].closed);
  EXPECT_NEAR(ls.components[0].length, 4.0 * M_PI, 1e-3);
  for (const auto& p : ls.components[0].points) EXPECT_NEAR(p.norm(), 2.0, 1e-12);  // Newton-projected
  EXPECT_NEAR(ls.min_grad, 4.0, 1e-9);  // |grad| = 2 |p| = 4 on the circle
}

TEST(LevelSet, LineIsAnOpenBranch) {
  const auto f = curve::make_expression_function("x - 0.3");
  const LevelSet ls = trace_level_set(*f, sample_grid(*f, {-1, -1, 1, 1}, 50));
  ASSERT_EQ(ls.components.size(), 1u);
  EXPECT_FALSE(ls.components[0].closed);
  EXPECT_TRUE(ls.components[0].touches_box);
}

TEST(Check, PaperCurvePassesEveryCheck) {
  for (const char* s : {"scenarios/fig6_2_r14.yaml", "scenarios/fig6_4_r14.yaml", "scenarios/fig6_6_r14.yaml"}) {
    const CheckReport r = check_scenario(load(s));
    for (const auto& f : r.findings) EXPECT_EQ(f.status, Status::pass) << s << ": " << f.name << ": " << f.message;
    // The only critical point of 0.3x^4 - 0.03x^2y^2 + 0.3y^4 - 1 is the
    // origin (1.2x^2 = 0.06y^2 and 1.2y^2 = 0.06x^2 force x = y = 0), a
    // minimum with alpha1 = -1 < 0: repelling.
    ASSERT_EQ(r.critical_points.size(), 1u);
    EXPECT_NEAR(r.critical_points[0].p.norm(), 0.0, 1e-6);
    EXPECT_NEAR(r.critical_points[0].alpha1, -1.0, 1e-12);
    EXPECT_EQ(r.critical_points[0].effect, "repelling");
    EXPECT_EQ(r.assumption3.holds, r.assumption3.pairs);
    EXPECT_GT(r.assumption3.pairs, 1000u);
    EXPECT_LT(r.seconds, 5.0);
  }
}

TEST(Check, PaperCurveLengthMatchesPolarQuadrature) {
  // Independent length: r(theta) from 0.3 r^4 (c^4 + s^4) - 0.03 r^4 c^2 s^2 = 1,
  // z = -0.5 r^2 - 1, integrated over theta with the midpoint rule.
  const int n = 200000;
  auto point = [](double th) {
    const double c = std::cos(th), s = std::sin(th);
    const double r = std::pow(1.0 / (0.3 * (c * c * c * c + s * s * s * s) - 0.03 * c * c * s * s), 0.25);
    return Vec3(r * c, r * s, -0.5 * r * r - 1.0);
  };
  double L = 0.0;
  for (int k = 0; k < n; ++k) L += (point(2 * M_PI * (k + 1) / n) - point(2 * M_PI * k / n)).norm();
  const CheckReport r = check_scenario(load("scenarios/fig6_6_r14.yaml"));
  EXPECT_NEAR(r.gamma_length, L, 2e-3 * L);
  EXPECT_EQ(r.capacity_bound, static_cast<int>(std::floor(L / 1.3)));
}

TEST(Check, CrowdedTeamWarnsAboveTheEstimate) {
  const CheckReport r = check_scenario(load("scenarios/crowded_8.yaml"));
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(finding(r, "team_size").status, Status::warn);
}

TEST(Check, SensingRadiusTooSmallFails) {
  // fig6_6: R = 1.0 <= 2r~ + eps = 1.3.
  const CheckReport r = check_scenario(load("scenarios/fig6_6.yaml"));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(finding(r, "sensing_radius").status, Status::fail);
  EXPECT_NE(finding(r, "sensing_radius").message.find("R_i <= 2r~ + eps"), std::string::npos);
}

TEST(Check, StartsTooCloseFail) {
  const CheckReport r = check_scenario(load("tests/analysis/close_starts.yaml"));
  EXPECT_EQ(finding(r, "separation").status, Status::fail);
  EXPECT_NE(finding(r, "separation").message.find("(2.2, 1, -1)"), std::string::npos);
}

TEST(Check, TwoComponentsFail) {
  const CheckReport r = check_scenario(load("tests/analysis/two_components.yaml"));
  EXPECT_EQ(finding(r, "components").status, Status::fail);
  ASSERT_EQ(r.region.gamma.components.size(), 2u);
  // The ovals (x^2 - 4)^2 + y^2 = 1 span |x| in [sqrt 3, sqrt 5].
  for (const auto& c : r.region.gamma.components)
    for (const auto& p : c.points) {
      EXPECT_GE(std::abs(p.x()), std::sqrt(3.0) - 1e-9);
      EXPECT_LE(std::abs(p.x()), std::sqrt(5.0) + 1e-9);
    }
}

TEST(Check, AttractingCriticalPointFails) {
  const CheckReport r = check_scenario(load("tests/analysis/attracting.yaml"));
  const Finding& f = finding(r, "critical_points");
  EXPECT_EQ(f.status, Status::fail);
  EXPECT_NE(f.message.find("local minimum of alpha1"), std::string::npos);
  bool found = false;
  for (const auto& c : r.critical_points)
    if (c.effect == "attracting") {
      found = true;
      EXPECT_GT(c.alpha1, 0.0);
      EXPECT_NEAR(c.p.y(), 0.0, 1e-9);  // symmetric in y
      EXPECT_GT(c.p.x(), 2.5);
      EXPECT_LT(c.p.x(), 3.0);
    }
  EXPECT_TRUE(found);
}

TEST(Check, NarrowChannelFailsAssumption3) {
  const CheckReport r = check_scenario(load("tests/analysis/channel.yaml"));
  const Finding& f = finding(r, "pairs");
  EXPECT_EQ(f.status, Status::fail) << f.message;
  EXPECT_NE(f.message.find("(i) the integral curve"), std::string::npos) << f.message;
  EXPECT_LT(r.assumption3.holds, r.assumption3.pairs);
  EXPECT_EQ(finding(r, "components").status, Status::pass);
  EXPECT_EQ(finding(r, "critical_points").status, Status::pass);
}

TEST(Check, ShortNeckWithDivergingArcsPasses) {
  // Cassini peanut with a 0.4 m neck: of two robots 2r~ apart across the
  // neck, the one with priority (ahead, Def. 6) moves away from the other.
  const CheckReport r = check_scenario(load("tests/analysis/neck.yaml"));
  for (const auto& f : r.findings) EXPECT_EQ(f.status, Status::pass) << f.name << ": " << f.message;
  // Critical points: minima at (+-2, 0), saddle at the origin.
  ASSERT_EQ(r.critical_points.size(), 3u);
  EXPECT_EQ(r.critical_points[1].effect, "saddle");
  EXPECT_NEAR(r.critical_points[0].p.x(), -2.0, 1e-9);
}

TEST(Check, TiltedEllipsePasses) {
  const CheckReport r = check_scenario(load("tests/analysis/ellipse_tilted.yaml"));
  for (const auto& f : r.findings) EXPECT_EQ(f.status, Status::pass) << f.name << ": " << f.message;
}

TEST(Check, FigureEightHasACriticalPointOnGamma) {
  // Lemniscate (x^2+y^2)^2 - 2(x^2-y^2): crosses itself at the origin (grad = 0 there).
  io::Scenario sc = load("tests/analysis/ellipse_tilted.yaml");
  sc.curve = curve::Curve(curve::make_expression_function("(x^2+y^2)^2 - 2*(x^2-y^2)"),
                          curve::make_expression_function("1"), 1.0);
  const CheckReport r = check_scenario(sc);
  EXPECT_EQ(finding(r, "simple").status, Status::fail);
  EXPECT_EQ(finding(r, "lemma3").status, Status::fail);
  bool origin = false;
  for (const auto& c : r.critical_points) origin = origin || (c.p.norm() < 1e-6 && c.effect == "on Gamma");
  EXPECT_TRUE(origin);
}

}  // namespace
}  // namespace perimeter::analysis

#include "perimeter/analysis/capacity.hpp"

namespace perimeter::analysis {
namespace {

TEST(Capacity, ChordPackingOnACircle) {
  // Radius 1, d = 1: chords of 1 subtend 60 degrees: exactly 6 fit (the
  // greedy needs the 6th to be >= 1 from the first: 60-degree steps,
  // so 6 when the polyline is fine); the arc bound is floor(2 pi) = 6.
  std::vector<Vec3> loop;
  for (int k = 0; k < 6000; ++k) loop.emplace_back(std::cos(2 * M_PI * k / 6000.0), std::sin(2 * M_PI * k / 6000.0), 0.0);
  EXPECT_EQ(chord_packing(loop, 0.999), 6);
  // d = 1.05: 2 asin(0.525) = 63.3 degrees per robot, 5 fit.
  EXPECT_EQ(chord_packing(loop, 1.05), 5);
}

TEST(Capacity, PaperCurveSixConvergeEightDeadlock) {
  io::Scenario sc = load("scenarios/fig6_6_r14.yaml");
  CapacityOptions opt;
  opt.runs = 3;
  opt.n_min = 6;
  opt.n_max = 8;
  opt.duration = 150;  // from random starts in B, 60 s is not always enough to reach V < 1e-4
  const CapacityReport r = estimate_capacity(sc, opt);
  EXPECT_EQ(r.arc_bound, 7);
  ASSERT_EQ(r.rows.size(), 3u);
  EXPECT_EQ(r.rows[0].converged, 3) << capacity_text(r);  // N = 6
  EXPECT_EQ(r.rows[2].deadlock, 3) << capacity_text(r);   // N = 8
  for (const auto& row : r.rows) EXPECT_EQ(row.collisions, 0);
}

TEST(Capacity, RandomStartsAreInBAndSeparated) {
  io::Scenario sc = load("scenarios/fig6_6_r14.yaml");
  const Region R = find_region(sc);
  const auto pts = random_starts(sc, R, 7, 42);
  ASSERT_EQ(pts.size(), 7u);
  for (std::size_t i = 0; i < pts.size(); ++i) {
    EXPECT_TRUE(R.in_B(sc.curve, pts[i]));
    for (std::size_t j = i + 1; j < pts.size(); ++j) EXPECT_GT((pts[i] - pts[j]).norm(), 1.3);
  }
}

}  // namespace
}  // namespace perimeter::analysis
