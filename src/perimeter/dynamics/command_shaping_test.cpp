// SPDX-License-Identifier: MIT
#include "perimeter/dynamics/command_shaping.hpp"

#include <gtest/gtest.h>

#include "perimeter/core/error.hpp"

namespace perimeter::dynamics {
namespace {

TEST(CommandShaping, HandWorkedExample) {
  // dt = 0.02 s, q0 = (1, 2, 3), at rest.
  // t1: u1 = (0.2, 0, -0.1): q_d = (1 + 0.004, 2, 3 - 0.002) = (1.004, 2, 2.998),
  //     qdot_d = u1, qddot_d = (u1 - 0) / 0.02 = (10, 0, -5).
  // t2: u2 = (0.1, 0.1, -0.1): q_d = (1.004 + 0.002, 2 + 0.002, 2.998 - 0.002)
  //     = (1.006, 2.002, 2.996), qddot_d = (-0.1, 0.1, 0) / 0.02 = (-5, 5, 0).
  // t3: u3 = u2: q_d = (1.008, 2.004, 2.994), qddot_d = 0.
  CommandShapingState st = make_command_shaping_state(Vec3(1, 2, 3));
  const double dt = 0.02;
  const DesiredState d1 = shape_command(st, Vec3(0.2, 0.0, -0.1), dt);
  EXPECT_LT((d1.q_d - Vec3(1.004, 2.0, 2.998)).norm(), 1e-15);
  EXPECT_EQ(d1.qdot_d, Vec3(0.2, 0.0, -0.1));
  EXPECT_LT((d1.qddot_d - Vec3(10.0, 0.0, -5.0)).norm(), 1e-13);
  EXPECT_EQ(d1.psi_d, 0.0);
  EXPECT_EQ(d1.Omega_d, Vec3::Zero());

  const DesiredState d2 = shape_command(st, Vec3(0.1, 0.1, -0.1), dt);
  EXPECT_LT((d2.q_d - Vec3(1.006, 2.002, 2.996)).norm(), 1e-15);
  EXPECT_LT((d2.qddot_d - Vec3(-5.0, 5.0, 0.0)).norm(), 1e-13);

  const DesiredState d3 = shape_command(st, Vec3(0.1, 0.1, -0.1), dt);
  EXPECT_LT((d3.q_d - Vec3(1.008, 2.004, 2.994)).norm(), 1e-15);
  EXPECT_EQ(d3.qddot_d, Vec3::Zero());
  EXPECT_EQ(st.q_prev, d3.q_d);
  EXPECT_EQ(st.u_prev, Vec3(0.1, 0.1, -0.1));
}

TEST(CommandShaping, ShaperMatchesTheFreeFunctionAndChecksDt) {
  // The class is the free function with a validated dt: same outputs.
  CommandShaper shaper(CommandShapingParams{0.02}, Vec3(1, 2, 3));
  CommandShapingState st = make_command_shaping_state(Vec3(1, 2, 3));
  for (const Vec3& u : {Vec3(0.2, 0, -0.1), Vec3(0.1, 0.1, -0.1), Vec3(0, 0, 0)}) {
    const DesiredState a = shaper.update(u);
    const DesiredState b = shape_command(st, u, 0.02);
    EXPECT_EQ(a.q_d, b.q_d);
    EXPECT_EQ(a.qddot_d, b.qddot_d);
  }
  EXPECT_THROW(CommandShaper(CommandShapingParams{0.0}, Vec3::Zero()), InputError);
  EXPECT_THROW(CommandShaper(CommandShapingParams{-0.02}, Vec3::Zero()), InputError);
}

TEST(CommandShaping, ConstantCommandIntegratesToARamp) {
  // Invariant: with u constant, q_d after n updates is q0 + n u dt and
  // qddot_d is 0 from the second update on.
  CommandShapingState st = make_command_shaping_state(Vec3::Zero());
  const Vec3 u(0.2, -0.1, 0.05);
  DesiredState d;
  for (int n = 1; n <= 500; ++n) {
    d = shape_command(st, u, 0.02);
    if (n > 1) {
      EXPECT_EQ(d.qddot_d, Vec3::Zero());
    }
  }
  EXPECT_LT((d.q_d - 500 * 0.02 * u).norm(), 1e-13);
}

}  // namespace
}  // namespace perimeter::dynamics
