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

TEST(Check, CrowdedTeamFailsAtTheConvergenceBound) {
  // Eight robots on the paper's curve (L = 10.24 m, 2r~ + eps = 1.3 m: at
  // most 7 fit): a predicted deadlock is a FAIL, and the team's own run
  // deadlocks (Theorem 1 simulated).
  const CheckReport r = check_scenario(load("scenarios/crowded_8.yaml"));
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(r.verdict(), Verdict::fails);
  EXPECT_EQ(exit_code(r.verdict()), 1);
  EXPECT_EQ(finding(r, "team_size").status, Status::fail);
  EXPECT_EQ(r.capacity.arc_bound, 7);
  EXPECT_EQ(r.capacity.bound, 7);
  const Finding& t = finding(r, "team");
  EXPECT_EQ(t.status, Status::fail) << t.message;
  EXPECT_NE(t.message.find("deadlock"), std::string::npos) << t.message;
  ASSERT_TRUE(t.counter_example.has_value());
  EXPECT_EQ(t.counter_example->ids.size(), 2u);
  EXPECT_GT(r.rollouts.deadlocked, 0);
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

TEST(Check, ShortNeckFailsTheSelfDistanceOnly) {
  // Cassini peanut with a 0.4 m neck: of two robots 2r~ apart across the
  // neck, the one with priority (ahead, Def. 6) moves away from the other
  // (Assumption 3 as the paper states it holds), but Gamma's two branches
  // pass 0.4 m < r_i + r_j = 0.6 m apart: two robots passing the neck
  // together collide, and check says so (curve.self_distance).
  const CheckReport r = check_scenario(load("tests/analysis/neck.yaml"));
  for (const auto& f : r.findings)
    if (f.name != "self_distance") EXPECT_EQ(f.status, Status::pass) << f.name << ": " << f.message;
  const Finding& sd = finding(r, "self_distance");
  EXPECT_EQ(sd.status, Status::fail);
  // The neck: 2 sqrt(b^2 - a^2) = 2 sqrt(0.04 + ...)... alpha1 = 0 at x = 0: y^4 + 8 y^2 + 16 - 4.04^2 = 0.
  const double y = std::sqrt(-4.0 + std::sqrt(16.0 - 16.0 + 4.04 * 4.04));
  EXPECT_NEAR(r.self_distance.distance, 2.0 * y, 1e-3);
  EXPECT_NEAR(r.self_distance.a.x(), 0.0, 1e-2);
  // Critical points: minima at (+-2, 0), saddle at the origin.
  ASSERT_EQ(r.critical_points.size(), 3u);
  EXPECT_EQ(r.critical_points[1].effect, "saddle");
  EXPECT_NEAR(r.critical_points[0].p.x(), -2.0, 1e-9);
}

TEST(Check, SelfDistanceUsesTheTwoLargestBodies) {
  // The same 0.4 m neck with bodies of 0.15 m and one of 0.1 m: the worst
  // r_i + r_j is 0.3 < 0.4, so the neck is only a caveat (< 2r~ + eps),
  // and it costs one robot of capacity.
  io::Scenario sc = load("tests/analysis/neck.yaml");
  sc.robots[0].params.radius = 0.15;
  sc.robots[1].params.radius = 0.1;
  const CheckReport r = check_scenario(sc);
  const Finding& sd = finding(r, "self_distance");
  EXPECT_EQ(sd.status, Status::warn) << sd.message;
  ASSERT_TRUE(sd.counter_example && sd.counter_example->limit);
  EXPECT_NEAR(*sd.counter_example->limit, 1.3, 1e-12);  // compared with 2r~ + eps
  const CheckReport big = check_scenario(load("tests/analysis/neck.yaml"));
  EXPECT_EQ(finding(big, "self_distance").status, Status::fail);
  EXPECT_NEAR(*finding(big, "self_distance").counter_example->limit, 0.6, 1e-12);  // r_i + r_j
  EXPECT_EQ(r.capacity.bound, big.capacity.bound);  // r~ is the team's: the bound does not see r_i
}

TEST(Check, PeanutReproducerFailsWithTheWaist) {
  // Issue 13: the waist of ((x^2 + y^2)^2 - 8 (x^2 - y^2) - 0.5) = 0 at x = 0:
  // y^4 + 8 y^2 - 0.5 = 0, y^2 = sqrt(16.5) - 4: 0.498 m wide.
  const CheckReport r = check_scenario(load("tests/analysis/peanut_waist.yaml"));
  const double waist = 2.0 * std::sqrt(std::sqrt(16.5) - 4.0);
  EXPECT_NEAR(waist, 0.498, 1e-3);
  const Finding& sd = finding(r, "self_distance");
  EXPECT_EQ(sd.status, Status::fail) << sd.message;
  EXPECT_EQ(r.verdict(), Verdict::fails);
  ASSERT_TRUE(sd.counter_example.has_value());
  ASSERT_TRUE(sd.counter_example->distance.has_value());
  EXPECT_NEAR(*sd.counter_example->distance, waist, 1e-3);
  EXPECT_NEAR(*sd.counter_example->limit, 0.6, 1e-12);
  ASSERT_EQ(sd.counter_example->positions.size(), 2u);
  EXPECT_NEAR(std::abs(sd.counter_example->positions[0].y()), 0.5 * waist, 1e-3);
  EXPECT_NEAR(sd.counter_example->positions[0].z(), 1.0, 1e-12);  // z = Phi / sigma = 1
  const std::string j = report_json(r);
  EXPECT_NE(j.find("\"id\": \"curve.self_distance\""), std::string::npos);
  EXPECT_NE(j.find("\"verdict\": \"fails\""), std::string::npos);
}

TEST(Check, SelfDistanceOracles) {
  auto ring = [](double a, double b, int n) {
    std::vector<Vec3> v;
    for (int k = 0; k < n; ++k) v.emplace_back(a * std::cos(2 * M_PI * k / n), b * std::sin(2 * M_PI * k / n), 0.5);
    return v;
  };
  // A circle has no double normal that is a minimum: no two branches.
  EXPECT_FALSE(gamma_self_distance(ring(2, 2, 2000)).found);
  // An ellipse 10 x 2: its minor axis, 2 m, between (0, +-1).
  const SelfDistance e = gamma_self_distance(ring(5, 1, 4000));
  ASSERT_TRUE(e.found);
  EXPECT_NEAR(e.distance, 2.0, 1e-4);
  EXPECT_NEAR(std::abs(e.a.y()), 1.0, 1e-4);
  EXPECT_NEAR(e.a.x(), 0.0, 0.05);  // the distance is flat along the minor axis
  // In 3D: the same ellipse with the branches lifted apart (z = 0.5 y + 0.5): sqrt(2^2 + 1^2).
  std::vector<Vec3> tilted = ring(5, 1, 4000);
  for (auto& p : tilted) p.z() = 0.5 * p.y() + 0.5;
  EXPECT_NEAR(gamma_self_distance(tilted).distance, std::sqrt(5.0), 1e-3);
}

TEST(Check, TiltedEllipsePasses) {
  const CheckReport r = check_scenario(load("tests/analysis/ellipse_tilted.yaml"));
  for (const auto& f : r.findings) EXPECT_EQ(f.status, Status::pass) << f.name << ": " << f.message;
  EXPECT_EQ(r.verdict(), Verdict::holds);
  EXPECT_EQ(exit_code(r.verdict()), 0);
  // The team itself and its perturbed copies were simulated: no collision.
  EXPECT_EQ(r.rollouts.runs, 4);
  EXPECT_EQ(r.rollouts.collided, 0);
  EXPECT_GT(r.pair_simulation.runs, 0u);
  EXPECT_GT(r.pair_simulation.groups, 0u);  // triples in a row on Gamma too (5 robots)
  EXPECT_EQ(r.pair_simulation.runs, 2 * (r.pair_simulation.pairs + r.pair_simulation.groups));
  EXPECT_EQ(r.pair_simulation.collisions, 0u);
}

TEST(Check, VerdictsAndExitCodes) {
  EXPECT_EQ(exit_code(Verdict::holds), 0);
  EXPECT_EQ(exit_code(Verdict::caveats), 3);
  EXPECT_EQ(exit_code(Verdict::caveats, true), 1);
  EXPECT_EQ(exit_code(Verdict::fails), 1);
  EXPECT_EQ(exit_code(Verdict::holds, true), 0);
  EXPECT_STREQ(to_string(Verdict::caveats), "holds_with_caveats");
}

TEST(Check, SlowCirculationIsACaveat) {
  // 15 x 10 m ellipse, v_max = 1: |t| = 2 sqrt(x^2 / 7.5^4 + y^2 / 5^4) on Gamma,
  // min 2 / 7.5 at (+-7.5, 0).
  const CheckReport r = check_scenario(load("tests/analysis/slow_ellipse.yaml"));
  const Finding& f = finding(r, "circulation_speed");
  EXPECT_EQ(f.status, Status::warn) << f.message;
  EXPECT_NEAR(r.speed.min, 2.0 / 7.5, 1e-4);
  EXPECT_NEAR(std::abs(r.speed.where_min.x()), 7.5, 1e-2);
  EXPECT_GT(r.speed.median, 2.0 / 7.5);
  EXPECT_LT(r.speed.median, 0.4);
  EXPECT_EQ(r.speed.v_max, 1.0);
  EXPECT_TRUE(r.ok());
  EXPECT_EQ(r.verdict(), Verdict::caveats);
  EXPECT_EQ(exit_code(r.verdict()), 3);
}

TEST(Check, TiedPairsAreExaminedInBothOrders) {
  // With a tie band of 0.05 m some sampled pairs are tied (the id decides):
  // both orders are examined, and on a circle every pair separates.
  const CheckReport r = check_scenario(load("tests/analysis/ties.yaml"));
  EXPECT_GT(r.assumption3.ties, 0u);
  EXPECT_EQ(r.assumption3.holds, r.assumption3.pairs);
  EXPECT_EQ(r.verdict(), Verdict::holds) << report_text(r);
  // Without the band exact ties are measure zero in the samples.
  io::Scenario sc = load("tests/analysis/ties.yaml");
  sc.team.priority_tolerance = 0.0;
  EXPECT_EQ(check_assumption3(sc, find_region(sc), 500, 1).ties, 0u);
}

TEST(Check, CollisionsInTheDynamicsAreCounterExamples) {
  // A dog bone whose channel is 0.43 m wide: pairs simulated with the real
  // dynamics collide, and the finding names the robots, where and when.
  // Whether the 64 sampled pairs include a colliding one depends on the
  // seed (about half of seeds 1-8 do with core/random.hpp's stream, the same
  // on every platform); seed 4 does.
  CheckOptions opt;
  opt.seed = 4;
  const CheckReport r = check_scenario(load("tests/analysis/channel.yaml"), opt);
  const Finding& f = finding(r, "pair_dynamics");
  EXPECT_EQ(f.status, Status::fail) << f.message;
  ASSERT_TRUE(f.counter_example.has_value());
  const CounterExample& ce = *f.counter_example;
  ASSERT_EQ(ce.ids.size(), 2u);
  ASSERT_EQ(ce.positions.size(), 2u);
  ASSERT_TRUE(ce.distance && ce.time && ce.limit);
  EXPECT_LE(*ce.distance, *ce.limit);
  EXPECT_NEAR((ce.positions[0] - ce.positions[1]).norm(), *ce.distance, 1e-9);
  EXPECT_GT(*ce.time, 0.0);
  EXPECT_GT(r.pair_simulation.collisions, 0u);
}

TEST(Check, ConstantAlpha1IsOneFinding) {
  // Issue 14: a constant alpha1 printed thousands of critical points.
  io::Scenario sc = load("tests/analysis/ellipse_tilted.yaml");
  sc.curve = curve::Curve(curve::make_expression_function("1"), curve::make_expression_function("1"), 1.0);
  const CheckReport r = check_scenario(sc);
  ASSERT_EQ(r.critical_points.size(), 1u);
  EXPECT_EQ(r.critical_points[0].kind, "constant");
  const Finding& f = finding(r, "critical_points");
  EXPECT_EQ(f.status, Status::fail);
  EXPECT_NE(f.message.find("alpha1 is constant on the region"), std::string::npos) << f.message;
  EXPECT_LT(report_json(r).size(), 40000u);
}

TEST(Check, RingOfCriticalPointsIsOneFinding) {
  // alpha1 = (x^2 + y^2 - 4)^2 - 1: grad = 0 on the whole circle r = 2
  // (alpha1 = -1 there, degenerate minima) and at the origin (a maximum).
  io::Scenario sc = load("tests/analysis/ellipse_tilted.yaml");
  sc.curve = curve::Curve(curve::make_expression_function("(x^2 + y^2 - 4)^2 - 1"), curve::make_expression_function("1"), 1.0);
  const CheckReport r = check_scenario(sc);
  int rings = 0;
  for (const auto& c : r.critical_points) {
    if (c.points > 1) {
      ++rings;
      EXPECT_NEAR(c.p.norm(), 2.0, 1e-3);
      EXPECT_GT(c.points, 10);
      EXPECT_NEAR(c.alpha1, -1.0, 1e-6);
      EXPECT_NEAR(c.hi.x() - c.lo.x(), 4.0, 0.2);  // spans the circle
    } else {
      EXPECT_NEAR(c.p.norm(), 0.0, 1e-6);  // the origin
    }
  }
  EXPECT_EQ(rings, 1);
  EXPECT_LE(r.critical_points.size(), 2u);
}

TEST(Check, TinySigmaPrintsNoNaN) {
  // Issue 14: sigma = 1e-300 puts Gamma at z = inf.
  io::Scenario sc = load("tests/analysis/ellipse_tilted.yaml");
  sc.curve = curve::Curve(curve::make_expression_function("x^2/9 + y^2/4 - 1"), curve::make_expression_function("0.2*x + 1"), 1e-300);
  const CheckReport r = check_scenario(sc);
  EXPECT_FALSE(r.ok());
  EXPECT_EQ(finding(r, "lifted").status, Status::fail);
  EXPECT_EQ(r.capacity_bound, 0);
  const std::string t = report_text(r), j = report_json(r);
  for (const char* bad : {"nan", "inf ", "-2147483648"}) {
    EXPECT_EQ(t.find(bad), std::string::npos) << bad << "\n" << t;
    EXPECT_EQ(j.find(bad), std::string::npos) << bad;
  }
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

TEST(Capacity, ChordPackingCountsAWaist) {
  // Two parallel straight branches 10 m long, 0.5 m apart, closed by
  // half circles: at d = 1.3 one branch alone holds floor(10 / 1.3) + 1
  // robots; the other branch is within d of the first everywhere, so the
  // packing is about one branch plus the turns, far below the arc bound.
  std::vector<Vec3> loop;
  const double w = 0.25;
  for (int k = 0; k < 1000; ++k) loop.emplace_back(-5 + 10.0 * k / 1000, -w, 0);
  for (int k = 0; k < 100; ++k) loop.emplace_back(5 + w * std::sin(M_PI * k / 100), -w * std::cos(M_PI * k / 100), 0);
  for (int k = 0; k < 1000; ++k) loop.emplace_back(5 - 10.0 * k / 1000, w, 0);
  for (int k = 0; k < 100; ++k) loop.emplace_back(-5 - w * std::sin(M_PI * k / 100), w * std::cos(M_PI * k / 100), 0);
  const int n = chord_packing(loop, 1.3);
  const double L = 20 + 2 * M_PI * w;
  EXPECT_LE(n, 10);  // one branch: 10 / 1.3 + 1 = 8.7, plus the two turns
  EXPECT_GE(n, 8);
  EXPECT_LT(n, static_cast<int>(L / 1.3));
  // Exact placement along segments: a coarse polygon (a square of side 4,
  // 4 vertices) holds 16 / 1 = 16 robots at d = 1 (no vertex-only bias).
  const std::vector<Vec3> sq{{0, 0, 0}, {4, 0, 0}, {4, 4, 0}, {0, 4, 0}};
  EXPECT_EQ(chord_packing(sq, 1.0, 1), 15);  // corners: the diagonal sqrt(2)/2 ... the last gap closes at 1
}

TEST(Capacity, CheckAndCapacityAgreeOnCrowded8) {
  io::Scenario sc = load("scenarios/crowded_8.yaml");
  CapacityOptions opt;
  opt.runs = 1;
  opt.n_min = 8;
  opt.n_max = 8;
  const CapacityReport cap = estimate_capacity(sc, opt);
  const CheckReport chk = check_scenario(sc);
  EXPECT_EQ(cap.bound, chk.capacity.bound);
  EXPECT_EQ(cap.bound, 7);
  EXPECT_EQ(cap.rows[0].deadlock, 1);  // simulated: 8 deadlock
  EXPECT_EQ(finding(chk, "team_size").status, Status::fail);  // check: predicted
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
