// SPDX-License-Identifier: MIT
// Tests of eq. (4), Defs 1-6 and eq. (5): hand-derived values and the
// paper's invariants over seeded random inputs.
#include "perimeter/control/controller.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <limits>
#include <cstdint>
#include <cmath>
#include <random>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/expression_function.hpp"
#include "perimeter/testing/invariants.hpp"

namespace perimeter::control {
namespace {

TeamParams team(double rt = 0.6, double eps = 0.1, double vmax = 0.2) {
  TeamParams t;
  t.augmented_radius = rt;
  t.epsilon = eps;
  t.v_max = vmax;
  return t;
}

// The circle x^2 + y^2 = 9 in the plane z = 0: alpha1 = x^2 + y^2 - 9,
// Phi = 0, sigma = 1, so alpha2 = z.
curve::Curve circle() {
  return curve::Curve(curve::make_expression_function("x^2 + y^2 - 9"),
                      curve::make_expression_function("0"), 1.0);
}

TEST(ProjectF, KeepsBWhenNotCompeting) {
  const Vec3 g(1, 0, 0), b(2, 3, 4);
  EXPECT_EQ(project_f(g, b), b);            // g.b = 2 >= 0
  EXPECT_EQ(project_f(Vec3::Zero(), b), b);  // alpha_k = 0: no division
}

TEST(ProjectF, RemovesTheCompetingComponent) {
  // g = (1, 0, 0), b = (-2, 3, 4): g.b = -2 < 0, so f(b) = b - (-2/1) g = (0, 3, 4).
  const Vec3 f = project_f(Vec3(1, 0, 0), Vec3(-2, 3, 4));
  EXPECT_EQ(f, Vec3(0, 3, 4));
}

// Given the paper's curve and one robot at q = (1, 0, 0) with no neighbour.
// alpha1 = 0.3 - 1 = -0.7, grad alpha1 = (4 * 0.3, 0, 0) = (1.2, 0, 0).
// Phi = -0.5 * 1 - 1 = -1.5, alpha2 = 0 + 1.5 = 1.5, grad alpha2 = (-2 d x, 0, 1) = (1, 0, 1).
// g1 = 2 alpha1 grad alpha1 = (-1.68, 0, 0); g2 = 2 alpha2 grad alpha2 = (3, 0, 3).
// g1.g2 = -5.04 < 0, so both terms are projected:
//   f_a2(g1) = g1 - (-5.04 / 18) g2 = (-0.84, 0, 0.84),
//   f_a1(g2) = g2 - (-5.04 / 2.8224) g1 = (0, 0, 3).
// t = (1.2, 0, 0) x (1, 0, 1) = (0, -1.2, 0).
// u = -(-0.84, 0, 0.84) - (0, 0, 3) + (0, -1.2, 0) = (0.84, -1.2, -3.84).
TEST(Controller, PaperCurveSingleRobotByHand) {
  const Controller c(curve::make_paper_curve(), team());
  ControlOutput out;
  c.compute(Vec3(1, 0, 0), 0, RobotParams{}, {}, {}, out);
  EXPECT_NEAR(out.alpha1, -0.7, 1e-15);
  EXPECT_NEAR(out.alpha2, 1.5, 1e-15);
  EXPECT_NEAR(out.u.x(), 0.84, 1e-14);
  EXPECT_NEAR(out.u.y(), -1.2, 1e-14);
  EXPECT_NEAR(out.u.z(), -3.84, 1e-14);
  EXPECT_EQ(out.phi, 1.0);
  EXPECT_EQ(out.lambda, 1.0);
  EXPECT_EQ(out.rho, 1.0);
  EXPECT_EQ(out.detected, 0);
  EXPECT_EQ(out.state, ModulationState::free);
  // clip: |u| = sqrt(0.7056 + 1.44 + 14.7456) = sqrt(16.8912); v = 0.2 u / |u|.
  const double n = std::sqrt(16.8912);
  EXPECT_NEAR(out.v.x(), 0.2 * 0.84 / n, 1e-15);
  EXPECT_NEAR(out.v.norm(), 0.2, 1e-15);
}

// Given robot i at (3, 0, 0) on the circle (alpha1 = alpha2 = 0, t_i = (0, -6, 0))
// and robot j at (3, -D, 0), ahead of i along the circulation.
// alpha1(q_j) = D^2 > 0 = |alpha1(q_i)|: j not in Xi_phi^i; alpha2 equal: not in Xi_lambda^i.
// Lambda_ij = (0, D, 0).(0, -6, 0) = -6D; t_j = (6, -2D, 0) x (0, 0, 1) = (-2D, -6, 0),
// Lambda_ji = (0, -D, 0).t_j = 6D > Lambda_ij: j in Xi_rho^i, i yields tangentially.
struct PairCase {
  double D;
  double delta;       // Def. 3 with d1 = 1.3, R = 2
  double delta_star;  // Def. 4 with d0 = 1.2, d1 = 1.3
};

class TwoRobotsOnCircle : public ::testing::TestWithParam<PairCase> {};

TEST_P(TwoRobotsOnCircle, ModulationByHand) {
  const PairCase pc = GetParam();
  const Controller c(circle(), team());
  const RobotParams p{0.3, 2.0};
  const Vec3 qi(3, 0, 0), qj(3, -pc.D, 0);
  ControlOutput oi, oj;
  NeighbourReport ri[1], rj[1];
  const Vec3 ni[] = {qj};
  const Vec3 nj[] = {qi};
  const RobotId id_i[] = {0}, id_j[] = {1};  // i has the lower id
  c.compute(qi, 0, p, ni, id_j, oi, ri);
  c.compute(qj, 1, p, nj, id_i, oj, rj);

  ASSERT_TRUE(ri[0].detected);
  EXPECT_FALSE(ri[0].priority_phi);
  EXPECT_FALSE(ri[0].priority_lambda);
  EXPECT_TRUE(ri[0].priority_rho);
  EXPECT_NEAR(ri[0].delta, pc.delta, 1e-15);
  EXPECT_NEAR(ri[0].delta_star, pc.delta_star, 1e-15);
  // Robot i: phi = lambda = theta, rho = delta; u = rho t_i (alpha1 = alpha2 = 0).
  EXPECT_NEAR(oi.phi, pc.delta_star, 1e-15);
  EXPECT_NEAR(oi.lambda, pc.delta_star, 1e-15);
  EXPECT_NEAR(oi.rho, pc.delta, 1e-15);
  EXPECT_NEAR(oi.u.y(), -6.0 * pc.delta, 1e-14);
  EXPECT_EQ(oi.u.x(), 0.0);

  // Robot j: i is in Xi_phi^j (|alpha1(q_j)| = D^2 > 0) and, by the tie of
  // |alpha2| = 0 = 0, in Xi_lambda^j (i's id is lower: the total order of
  // docs/priority.md), not in Xi_rho^j, so phi_j = delta theta,
  // lambda_j = delta theta, rho_j = 1 and u_j = -phi_j f(g1) + t_j with
  // g1 = 2 D^2 (6, -2D, 0) and g2 = 0 (lambda_j multiplies f(g2) = 0).
  EXPECT_TRUE(rj[0].priority_phi);
  EXPECT_TRUE(rj[0].priority_lambda);
  EXPECT_FALSE(rj[0].priority_rho);
  EXPECT_NEAR(oj.phi, pc.delta * pc.delta_star, 1e-15);
  EXPECT_NEAR(oj.lambda, pc.delta * pc.delta_star, 1e-15);
  EXPECT_EQ(oj.rho, 1.0);
  const double D = pc.D;
  const Vec3 expect = -oj.phi * (2.0 * D * D) * Vec3(6, -2 * D, 0) + Vec3(-2 * D, -6, 0);
  EXPECT_NEAR((oj.u - expect).norm(), 0.0, 1e-13);
}

// D = 1.5 (> d1): delta = (2.25 - 1.69) / (4 - 1.69) = 0.56 / 2.31, delta* = 1.
// D = 1.25 (d0..d1): delta = 0, delta* = (1.5625 - 1.44) / (1.69 - 1.44) = 0.49.
// D = 1.1 (< d0): delta = 0, delta* = 0: both gradient terms stop.
// D = 1.3 (= d1): delta = 0, delta* = (1.69 - 1.44) / 0.25 = 1.
INSTANTIATE_TEST_SUITE_P(Branches, TwoRobotsOnCircle,
                         ::testing::Values(PairCase{1.5, 0.56 / 2.31, 1.0}, PairCase{1.25, 0.0, 0.49},
                                           PairCase{1.1, 0.0, 0.0}, PairCase{1.3, 0.0, 1.0},
                                           PairCase{1.9, (3.61 - 1.69) / 2.31, 1.0}));

// ---- Def. 6 with a total order (docs/priority.md) ----

// Given the circle (alpha1 = x^2 + y^2 - 9 is even, Phi = 0) and a pair
// mapped onto each other by a half turn about the z axis: q_j = (-x, -y, z).
// grad alpha1 flips sign, grad alpha2 = (0, 0, 1) does not, so t_j = -t_i and
// Lambda_ji = (q_j - q_i).t_j = (q_i - q_j).t_i = Lambda_ij EXACTLY; |alpha1|
// and |alpha2| tie too. Under the paper's strict sets neither robot yields
// (both rho = 1: the tangential term is never emergency-stopped, and such a
// pair stays tied for ever). With the total order the higher id yields in
// all three sets and the lower id in none.
// Delta^2 = 4 (0.36 + 0.09) = 1.8 > d1^2 = 1.69: delta = 0.11 / 2.31 (R = 2), delta* = 1.
TEST(PriorityTies, HalfTurnSymmetricPairTiesExactlyAndTheHigherIdYields) {
  const Controller c(circle(), team());
  const RobotParams p{0.3, 2.0};
  const Vec3 qa(0.6, 0.3, 0.1), qb(-0.6, -0.3, 0.1);
  const curve::CurveSample sa = circle().evaluate(qa), sb = circle().evaluate(qb);
  ASSERT_EQ((qa - qb).dot(sa.tangent), (qb - qa).dot(sb.tangent));  // the exact tie
  ASSERT_EQ(std::abs(sa.alpha1), std::abs(sb.alpha1));
  ASSERT_EQ(std::abs(sa.alpha2), std::abs(sb.alpha2));
  const double delta = 0.11 / 2.31;
  for (const auto& [id_a, id_b] : {std::pair<RobotId, RobotId>{0, 1}, {7, 2}, {-3, 4}}) {
    ControlOutput oa, ob;
    NeighbourReport ra[1], rb[1];
    const Vec3 na[] = {qb}, nb[] = {qa};
    const RobotId ia[] = {id_b}, ib[] = {id_a};
    c.compute(qa, id_a, p, na, ia, oa, ra);
    c.compute(qb, id_b, p, nb, ib, ob, rb);
    const bool a_first = id_a < id_b;
    const ControlOutput& winner = a_first ? oa : ob;
    const ControlOutput& loser = a_first ? ob : oa;
    const NeighbourReport& wr = a_first ? ra[0] : rb[0];
    const NeighbourReport& lr = a_first ? rb[0] : ra[0];
    EXPECT_FALSE(wr.priority_phi || wr.priority_lambda || wr.priority_rho);
    EXPECT_TRUE(lr.priority_phi && lr.priority_lambda && lr.priority_rho);
    EXPECT_EQ(winner.rho, 1.0);
    EXPECT_EQ(winner.phi, 1.0);
    EXPECT_NEAR(loser.rho, delta, 1e-15);     // eq. (5): rho = xi_rho = |delta|
    EXPECT_NEAR(loser.phi, delta, 1e-15);     // xi_phi theta, theta = 1
    EXPECT_NEAR(loser.lambda, delta, 1e-15);
    EXPECT_EQ(loser.state, ModulationState::yielding);
  }
}

// Given i at (3, 0, 0) on the circle and j at (3, -1.5, 0) ahead of it:
// Lambda_ij = -6 D = -9, Lambda_ji = 6 D = 9 (TwoRobotsOnCircle), a gap of
// 18; |t_i| = 6, |t_j| = |(-3, -6, 0)| = sqrt(45). The band is
// tol (6 + sqrt(45)) / 2: tol = 1 gives 6.354 < 18 (the paper decides: i
// yields although its id is lower); tol = 3 gives 19.06 > 18 (a near tie:
// the lower id, i, has priority and j yields).
TEST(PriorityTies, BandDecidesNearTiesByIdAndLeavesTheRestToThePaper) {
  const RobotParams p{0.3, 2.0};
  const Vec3 qi(3, 0, 0), qj(3, -1.5, 0);
  const Vec3 ni[] = {qj}, nj[] = {qi};
  const RobotId id_i[] = {0}, id_j[] = {1};
  for (const double tol : {0.0, 1.0, 3.0}) {
    TeamParams t = team();
    t.priority_tolerance = tol;
    const Controller c(circle(), t);
    NeighbourReport ri[1], rj[1];
    ControlOutput oi, oj;
    c.compute(qi, 0, p, ni, id_j, oi, ri);
    c.compute(qj, 1, p, nj, id_i, oj, rj);
    const bool in_band = tol * 0.5 * (6.0 + std::sqrt(45.0)) >= 18.0;
    EXPECT_EQ(ri[0].priority_rho, !in_band) << "tol = " << tol;
    EXPECT_EQ(rj[0].priority_rho, in_band) << "tol = " << tol;
  }
}

// yields() over seeded random values, exact ties and values on the band's
// edge included: of every pair with distinct ids exactly one yields.
TEST(PriorityTies, ExactlyOneOfEveryPairYields) {
  std::mt19937_64 rng(613);
  std::uniform_real_distribution<double> U(-2.0, 2.0);
  std::uniform_int_distribution<int> I(-5, 5);
  for (int k = 0; k < 200000; ++k) {
    double a = U(rng), b = U(rng);
    const double band = (k % 3 == 0) ? 0.0 : std::abs(U(rng));
    if (k % 5 == 0) b = a;                       // exact tie
    if (k % 7 == 0 && band > 0) b = a - band;    // on the band's edge
    RobotId ia = I(rng), ib = I(rng);
    if (ia == ib) ++ib;
    EXPECT_NE(yields(a, b, band, ia, ib), yields(b, a, band, ib, ia)) << a << " " << b << " " << band;
  }
}

TEST(Controller, SensingRadiusBelowMarginGivesZeroDelta) {
  // R = 1.0 < d1 = 1.3 (the paper's Sec. 5.3): every detected neighbour has delta = 0,
  // and R = d1 exactly has the single point Delta = d1 with delta = 0 (no 0/0).
  const Controller c(circle(), team());
  for (const double R : {1.0, 1.3}) {
    ControlOutput o;
    NeighbourReport rep[1];
    const Vec3 nb[] = {Vec3(3, -R, 0)};
    const RobotId nb_id[] = {1};
    c.compute(Vec3(3, 0, 0), 0, RobotParams{0.3, R}, nb, nb_id, o, rep);
    ASSERT_TRUE(rep[0].detected);
    EXPECT_EQ(rep[0].delta, 0.0);
    EXPECT_EQ(o.rho, 0.0);
    EXPECT_TRUE(o.finite());
  }
}

TEST(LimitVelocity, ClipAndNormalize) {
  const Vec3 small(0.03, 0.04, 0), big(3, 4, 0), zero(0, 0, 0);
  EXPECT_EQ(limit_velocity(small, 0.2, Saturation::clip), small);
  EXPECT_NEAR((limit_velocity(big, 0.2, Saturation::clip) - Vec3(0.12, 0.16, 0)).norm(), 0, 1e-16);
  EXPECT_NEAR((limit_velocity(small, 0.2, Saturation::normalize) - Vec3(0.12, 0.16, 0)).norm(), 0, 1e-16);
  EXPECT_EQ(limit_velocity(zero, 0.2, Saturation::normalize), zero);  // u = 0 kept at 0
  EXPECT_EQ(limit_velocity(zero, 0.2, Saturation::clip), zero);
  // |v| by hand: |small| = 0.05, |big| = 5.
  EXPECT_EQ(limited_speed(small.norm(), small.norm(), 0.2, Saturation::clip), small.norm());
  EXPECT_EQ(limited_speed(big.norm(), big.norm(), 0.2, Saturation::clip), 0.2);
  EXPECT_EQ(limited_speed(small.norm(), small.norm(), 0.2, Saturation::normalize), 0.2);
  EXPECT_EQ(limited_speed(0.0, 0.0, 0.2, Saturation::normalize), 0.0);
  EXPECT_EQ(limited_speed(0.0, 0.0, 0.2, Saturation::clip), 0.0);
}

// scaled (docs/saturation.md): v = v_max u / max(|u|, |u_free|).
// |u| = 0.05, |u_free| = 0.5: v = 0.2 u / 0.5 = (0.012, 0.016, 0), |v| = 0.02;
// |u| = 5 > |u_free| = 1: v = 0.2 u / 5 = (0.12, 0.16, 0) (never above v_max);
// u = u_free: exactly normalize.
TEST(LimitVelocity, ScaledKeepsTheModulationsSlowdown) {
  const Vec3 small(0.03, 0.04, 0), big(3, 4, 0), zero(0, 0, 0);
  EXPECT_NEAR((limit_velocity(small, 0.05, 0.5, 0.2, Saturation::scaled) - Vec3(0.012, 0.016, 0)).norm(), 0, 1e-17);
  EXPECT_NEAR(limited_speed(0.05, 0.5, 0.2, Saturation::scaled), 0.02, 1e-17);
  EXPECT_NEAR((limit_velocity(big, 5.0, 1.0, 0.2, Saturation::scaled) - Vec3(0.12, 0.16, 0)).norm(), 0, 1e-16);
  EXPECT_EQ(limited_speed(5.0, 1.0, 0.2, Saturation::scaled), 0.2);
  EXPECT_EQ(limit_velocity(small, 0.05, 0.05, 0.2, Saturation::scaled),
            limit_velocity(small, 0.05, 0.05, 0.2, Saturation::normalize));
  EXPECT_EQ(limit_velocity(zero, 0.0, 0.0, 0.2, Saturation::scaled), zero);
  EXPECT_EQ(limited_speed(0.0, 0.0, 0.2, Saturation::scaled), 0.0);
  for (const Saturation m : {Saturation::clip, Saturation::normalize, Saturation::scaled}) {
    Saturation back = Saturation::clip;
    ASSERT_TRUE(parse_saturation(to_string(m), back));
    EXPECT_EQ(back, m);
  }
  Saturation none = Saturation::clip;
  EXPECT_FALSE(parse_saturation("clamp", none));
}

// Given i on the circle at (3, 0, 0) yielding to j at (3, -1.5, 0) ahead
// (rho_i = delta = 0.56 / 2.31, TwoRobotsOnCircle) and u_i = rho_i t_i with
// t_i = (0, -6, 0): normalize sends v_max t / |t| (full speed: the slowdown
// of eq. (5) is undone), scaled sends v_max rho_i t / |t| (u_free = t_i).
TEST(Controller, ScaledSaturationSlowsAYieldingRobotOnGamma) {
  const RobotParams p{0.3, 2.0};
  const Vec3 qi(3, 0, 0), qj(3, -1.5, 0);
  const Vec3 ni[] = {qj}, nj[] = {qi};
  const RobotId id_i[] = {0}, id_j[] = {1};
  TeamParams tn = team(), ts = team();
  tn.saturation = Saturation::normalize;
  ts.saturation = Saturation::scaled;
  const Controller cn(circle(), tn), cs(circle(), ts);
  ControlOutput on, os, onj, osj;
  cn.compute(qi, 0, p, ni, id_j, on);
  cs.compute(qi, 0, p, ni, id_j, os);
  const double delta = 0.56 / 2.31;
  ASSERT_NEAR(os.rho, delta, 1e-15);
  EXPECT_NEAR((on.v - Vec3(0, -0.2, 0)).norm(), 0.0, 1e-16);
  EXPECT_NEAR((os.v - Vec3(0, -0.2 * delta, 0)).norm(), 0.0, 1e-16);
  EXPECT_NEAR(os.speed, 0.2 * delta, 1e-16);
  // j yields in phi (|alpha1(q_j)| = D^2 > 0 = |alpha1(q_i)|): phi_j = delta,
  // u_j = -delta f(g1) + t_j, u_free_j = -f(g1) + t_j (TwoRobotsOnCircle).
  cs.compute(qj, 1, p, nj, id_i, osj);
  const double D = 1.5;
  const Vec3 g1 = 2.0 * D * D * Vec3(6, -2 * D, 0), tj(-2 * D, -6, 0);
  const Vec3 uj = -delta * g1 + tj, uj_free = -g1 + tj;  // g2 = 0: f(g1) = g1
  EXPECT_NEAR((osj.v - 0.2 * uj / std::max(uj.norm(), uj_free.norm())).norm(), 0.0, 1e-15);
  // A robot that detects no one is free: scaled sends exactly what normalize sends.
  for (const Vec3& q : {Vec3(3, 0, 0.5), Vec3(1, 2, -1), Vec3(-4, 0.3, 2)}) {
    cn.compute(q, 0, p, {}, {}, onj);
    cs.compute(q, 0, p, {}, {}, osj);
    EXPECT_EQ(osj.v, onj.v);
    EXPECT_EQ(osj.speed, onj.speed);
  }
}

TEST(Select, PicksTheBitsOfOneValue) {
  const double inf = std::numeric_limits<double>::infinity(), nan = std::nan("");
  for (const double a : {1.5, -0.0, 0.0, inf, -inf}) {
    for (const double b : {2.0, -0.0, -inf}) {
      EXPECT_EQ(std::bit_cast<std::uint64_t>(select(true, a, b)), std::bit_cast<std::uint64_t>(a));
      EXPECT_EQ(std::bit_cast<std::uint64_t>(select(false, a, b)), std::bit_cast<std::uint64_t>(b));
    }
  }
  EXPECT_TRUE(std::isnan(select(true, nan, 1.0)));
  EXPECT_EQ(select(false, nan, 1.0), 1.0);  // the value not selected never leaks
}

TEST(LimitVelocity, SpeedIsTheLimitedCommandsNorm) {
  // Seeded random u over many magnitudes: out.speed equals |v| to rounding,
  // and exactly min(|u|, v_max) / v_max.
  std::uint64_t x = 0x9E3779B97F4A7C15ull;
  const auto next = [&] {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    return static_cast<double>(x >> 11) * 0x1.0p-53 * 2.0 - 1.0;
  };
  for (int k = 0; k < 2000; ++k) {
    const Vec3 u = Vec3(next(), next(), next()) * std::pow(10.0, 3.0 * next());
    for (const Saturation m : {Saturation::clip, Saturation::normalize}) {
      const double n = u.norm();
      const Vec3 v = limit_velocity(u, 0.2, m);
      const double sp = limited_speed(n, n, 0.2, m);
      EXPECT_NEAR(sp, v.norm(), 4e-16 * std::max(1.0, sp));
      EXPECT_EQ(sp, m == Saturation::clip ? std::min(n, 0.2) : 0.2);
    }
  }
}

TEST(TeamParams, RejectsImpossibleValues) {
  TeamParams bad_tol = team();
  bad_tol.priority_tolerance = -0.01;
  EXPECT_THROW(bad_tol.validate(), InputError);
  bad_tol.priority_tolerance = std::nan("");
  EXPECT_THROW(bad_tol.validate(), InputError);
  for (const TeamParams& t : {team(0.0), team(0.6, 0.0), team(0.6, -1.0), team(0.6, 0.1, 0.0),
                              team(std::nan(""), 0.1, 0.2), team(0.6, INFINITY, 0.2)}) {
    EXPECT_THROW(t.validate(), InputError);
  }
}

// ---- Properties over seeded random inputs (the paper's lemmas) ----

struct RandomCurves {
  std::vector<curve::Curve> curves;
  RandomCurves() {
    curves.push_back(curve::make_paper_curve());
    curves.push_back(circle());
    curves.push_back(curve::Curve(curve::make_expression_function("x^2 + y^2 - 9"),
                                  curve::make_expression_function("0.5*sin(x) + 0.2*y"), 1.0));
    curves.push_back(curve::Curve(curve::make_expression_function("x^2/4 + y^2 - 1 + 0.1*tanh(x*y)"),
                                  curve::make_expression_function("cos(x) - 0.3*exp(-y^2)"), -2.0));
  }
};

TEST(Properties, LyapunovDecreasesWithoutNeighbours) {
  // Lemma 1 and Lemma 4: with any phi, lambda in [0, 1] (here from the
  // controller with no neighbour: 1) grad V . u <= 0, and < 0 off Gamma
  // where grad alpha1 != 0.
  std::mt19937_64 rng(20130402);
  std::uniform_real_distribution<double> U(-4.0, 4.0);
  const RandomCurves rc;
  int strict = 0;
  for (const auto& cv : rc.curves) {
    const Controller c(cv, team());
    for (int k = 0; k < 2000; ++k) {
      const Vec3 q(U(rng), U(rng), U(rng));
      ControlOutput o;
      c.compute(q, 0, RobotParams{}, {}, {}, o);
      const double dV = testing::lyapunov_rate(cv, q, o.u);
      const double scale = 1e-12 * (1.0 + o.u.squaredNorm());
      EXPECT_LE(dV, scale) << "q = " << q.transpose();
      const curve::CurveSample s = cv.evaluate(q);
      if (s.alpha1 * s.alpha1 + s.alpha2 * s.alpha2 > 1e-6 && s.grad_alpha1.norm() > 1e-3) {
        EXPECT_LT(dV, 0.0) << "q = " << q.transpose();
        ++strict;
      }
      // Also with random modulation values.
      std::uniform_real_distribution<double> M(0.0, 1.0);
      const Vec3 u = vector_field(s, M(rng), M(rng), M(rng));
      EXPECT_LE(testing::lyapunov_rate(cv, q, u), 1e-12 * (1.0 + u.squaredNorm()));
    }
  }
  EXPECT_GT(strict, 4000);
}

TEST(Properties, TangentIsOrthogonalToBothGradients) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> U(-5.0, 5.0);
  const RandomCurves rc;
  for (const auto& cv : rc.curves) {
    for (int k = 0; k < 2000; ++k) {
      const curve::CurveSample s = cv.evaluate(Vec3(U(rng), U(rng), U(rng)));
      const double scale = s.tangent.norm() * (s.grad_alpha1.norm() + s.grad_alpha2.norm()) + 1e-300;
      EXPECT_LE(std::abs(s.tangent.dot(s.grad_alpha1)) / scale, 1e-14);
      EXPECT_LE(std::abs(s.tangent.dot(s.grad_alpha2)) / scale, 1e-14);
    }
  }
}

// Random tight teams: every output in [0, 1], the priority sets pairwise
// selective, outputs finite, and the overloads bit-identical.
TEST(Properties, ModulationOnRandomTightTeams) {
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> U(-1.5, 1.5), Rr(1.2, 2.2), rr(0.1, 0.3);
  const RandomCurves rc;
  std::size_t checked_pairs = 0;
  for (const auto& cv : rc.curves) {
    const Controller c(cv, team(0.61, 0.1, 0.25));
    for (int trial = 0; trial < 200; ++trial) {
      const int n = 8;
      std::vector<Vec3> q(n);
      std::vector<RobotParams> p(n);
      const Vec3 centre(2.5 * U(rng), 2.5 * U(rng), U(rng));
      for (int i = 0; i < n; ++i) {
        q[i] = centre + Vec3(U(rng), U(rng), U(rng));
        p[i] = RobotParams{rr(rng), Rr(rng)};
      }
      std::vector<std::vector<NeighbourReport>> rep(n, std::vector<NeighbourReport>(n - 1));
      for (int i = 0; i < n; ++i) {
        std::vector<Vec3> others;
        std::vector<RobotId> ids;
        std::vector<NeighbourSample> samples;
        for (int j = 0; j < n; ++j) {
          if (j == i) continue;
          others.push_back(q[j]);
          ids.push_back(j);
          samples.push_back(c.sample(q[j], j));
        }
        ControlOutput a, b;
        c.compute(q[i], i, p[i], others, ids, a, rep[i]);
        c.compute(q[i], cv.evaluate(q[i]), i, p[i], samples, b);
        ASSERT_TRUE(a.finite());
        for (const double m : {a.phi, a.lambda, a.rho, a.theta}) {
          EXPECT_GE(m, 0.0);
          EXPECT_LE(m, 1.0);
        }
        EXPECT_EQ(a.u, b.u);  // bit for bit
        EXPECT_EQ(a.v, b.v);
        EXPECT_LE(a.v.norm(), 0.25 * (1 + 1e-15));
      }
      // Pairwise selectivity (Def. 6 with the total order of docs/priority.md):
      // j in Xi^i <=> i not in Xi^j for EVERY pair where both detect, ties
      // included: exactly one robot of each pair yields.
      auto slot = [](int i, int j) { return j < i ? j : j - 1; };
      for (int i = 0; i < n; ++i) {
        for (int j = i + 1; j < n; ++j) {
          const NeighbourReport& a = rep[i][slot(i, j)];
          const NeighbourReport& b = rep[j][slot(j, i)];
          if (!a.detected || !b.detected) continue;
          EXPECT_NE(a.priority_phi, b.priority_phi);
          EXPECT_NE(a.priority_lambda, b.priority_lambda);
          EXPECT_NE(a.priority_rho, b.priority_rho);
          ++checked_pairs;
        }
      }
    }
  }
  EXPECT_GT(checked_pairs, 1000u);
}

TEST(Properties, ModulationIsContinuousInDistanceWhenRExceedsMargin) {
  // R = 1.6 > 2r~ + eps = 1.3: phi, lambda, rho are continuous in Delta at
  // every breakpoint (d0 = 1.2, d1 = 1.3, R), Sec. 3.
  const Controller c(circle(), team());
  const RobotParams p{0.3, 1.6};
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> U(-1, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const Vec3 qi(3 + 0.3 * U(rng), 0.3 * U(rng), 0.3 * U(rng));
    const Vec3 dir = Vec3(U(rng), U(rng), U(rng)).normalized();
    for (const double d : {1.2, 1.3, 1.6}) {
      ControlOutput lo, hi;
      const Vec3 a[] = {qi + (d - 1e-9) * dir};
      const Vec3 b[] = {qi + (d + 1e-9) * dir};
      const RobotId id[] = {1};
      c.compute(qi, 0, p, a, id, lo);
      c.compute(qi, 0, p, b, id, hi);
      EXPECT_NEAR(lo.phi, hi.phi, 1e-6) << "at Delta = " << d;
      EXPECT_NEAR(lo.lambda, hi.lambda, 1e-6) << "at Delta = " << d;
      EXPECT_NEAR(lo.rho, hi.rho, 1e-6) << "at Delta = " << d;
    }
  }
}

TEST(Properties, RobotBeyondSensingRadiusChangesNothing) {
  // Def. 1 and DESIGN.md "decentralized by construction".
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> U(-1, 1);
  const Controller c(curve::make_paper_curve(), team());
  for (int trial = 0; trial < 500; ++trial) {
    const RobotParams p{0.3, 1.4};
    const Vec3 qi(1.4 + 0.5 * U(rng), 0.5 * U(rng), -2 + 0.5 * U(rng));
    std::vector<Vec3> nb = {qi + Vec3(0.9, 0.3 * U(rng), 0.2 * U(rng)), qi + Vec3(-0.8, 0.5, 0.1 * U(rng))};
    ControlOutput base;
    std::vector<RobotId> ids = {1, 2};
    c.compute(qi, 0, p, nb, ids, base);
    const Vec3 dir = Vec3(U(rng), U(rng), U(rng)).normalized();
    nb.insert(nb.begin() + 1, qi + (1.4 + 1e-9 + 3.0 * (U(rng) + 1)) * dir);  // beyond R_i
    ids.insert(ids.begin() + 1, 3);
    ControlOutput with_far;
    c.compute(qi, 0, p, nb, ids, with_far);
    EXPECT_EQ(base.u, with_far.u);
    EXPECT_EQ(base.v, with_far.v);
    EXPECT_EQ(base.phi, with_far.phi);
    EXPECT_EQ(base.lambda, with_far.lambda);
    EXPECT_EQ(base.rho, with_far.rho);
    EXPECT_EQ(base.detected, with_far.detected);
  }
}

}  // namespace
}  // namespace perimeter::control
