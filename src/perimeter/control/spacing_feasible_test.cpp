// SPDX-License-Identifier: MIT
// Oracle for control::even_spacing_rho: on a circle of radius a, N robots
// evenly spaced (equal arcs and equal chords coincide) are d = 2 a sin(pi/N)
// apart; each detects the robots within R, the one ahead slows it by Def. 3's
// delta = (d^2 - (2r~ + eps)^2) / (R^2 - (2r~ + eps)^2) (the one behind has
// no priority over it), so rho_i = delta for every robot.
#include "perimeter/control/spacing_feasible.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <vector>

#include "perimeter/curve/expression_function.hpp"

namespace perimeter::control {
namespace {

struct Circle {
  curve::Curve curve;
  curve::ArcLength arc;
};

Circle circle(double a) {
  curve::Curve c(curve::make_expression_function("x^2 + y^2 - " + std::to_string(a * a)),
                 curve::make_expression_function("0"), 1.0);
  curve::ArcLength arc = curve::ArcLength::of_curve(c);
  return {c, arc};
}

TEST(EvenSpacingRho, OnACircleEveryRobotIsSlowedByDefThreesDeltaAtTheChord) {
  TeamParams team;  // r~ = 0.6, eps = 0.1: 2r~ + eps = 1.3
  team.augmented_radius = 0.6;
  team.epsilon = 0.1;
  const double d1 = 2 * team.augmented_radius + team.epsilon, R = 1.4;
  for (const double a : {5.0, 5.05, 5.1}) {
    const Circle c = circle(a);
    const Controller ctl(c.curve, team);
    const int n = 23;
    std::vector<RobotParams> params(n, RobotParams{0.3, R});
    std::vector<RobotId> ids(n);
    for (int k = 0; k < n; ++k) ids[static_cast<std::size_t>(k)] = k;
    const double d = 2 * a * std::sin(M_PI / n);
    ASSERT_GT(d, d1);
    ASSERT_LT(d, R);
    const double delta = (d * d - d1 * d1) / (R * R - d1 * d1);  // Def. 3
    for (const EvenPlacement pl : {EvenPlacement::equal_arcs, EvenPlacement::equal_chords}) {
      const EvenSpacingRho e = even_spacing_rho(ctl, c.arc, params, ids, 4, pl);
      EXPECT_NEAR(e.gap, 2 * M_PI * a / n, 1e-4 * a) << a;
      // The loop is a polyline through Gamma: its chords are shorter than
      // the circle's by O(h^2 / a), a relative 1e-5 here.
      EXPECT_NEAR(e.min_rho, delta, 2e-3) << "a = " << a;
      EXPECT_EQ(e.slowed, n) << "a = " << a;
    }
  }
  // Sparse: d > R, nobody detected, rho = 1.
  const Circle c = circle(6.0);
  const Controller ctl(c.curve, team);
  std::vector<RobotParams> params(20, RobotParams{0.3, 1.4});
  std::vector<RobotId> ids(20);
  for (int k = 0; k < 20; ++k) ids[static_cast<std::size_t>(k)] = k;
  const EvenSpacingRho e = even_spacing_rho(ctl, c.arc, params, ids, 4, EvenPlacement::equal_chords);
  EXPECT_EQ(e.min_rho, 1.0);
  EXPECT_EQ(e.slowed, 0);
}

}  // namespace
}  // namespace perimeter::control
