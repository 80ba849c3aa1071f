// SPDX-License-Identifier: MIT
#include "perimeter/dynamics/quadrotor.hpp"

#include <cmath>
#include <limits>
#include <random>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "perimeter/core/error.hpp"

namespace perimeter::dynamics {
namespace {

constexpr double kDt = 1e-3;  // 1 kHz

double orthonormality_error(const Mat3& R) {
  return (R.transpose() * R - Mat3::Identity()).cwiseAbs().maxCoeff();
}

// ---------------------------------------------------------------- helpers

TEST(Hat, HatTimesIsCrossAndVeeInvertsHat) {
  // Oracle: the defining property hat(x) y = x cross y, and vee(hat(x)) = x.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int n = 0; n < 100; ++n) {
    const Vec3 x(u(rng), u(rng), u(rng));
    const Vec3 y(u(rng), u(rng), u(rng));
    EXPECT_LT((hat(x) * y - x.cross(y)).norm(), 1e-14);
    EXPECT_EQ(vee(hat(x)), x);
    EXPECT_EQ(hat(x).transpose(), -hat(x));
  }
}

// ------------------------------------------------------------------ params

TEST(QuadrotorParams, PresetsAreValidAndMatchTheirSources) {
  const QuadrotorParams h = QuadrotorParams::hummingbird();
  EXPECT_NO_THROW(h.validate());
  EXPECT_DOUBLE_EQ(h.mass, 0.5);
  EXPECT_DOUBLE_EQ(h.c, 1.36e-7 / 5.57e-6);
  EXPECT_NEAR(h.f_max, 12.5325, 1e-12);  // 5.57e-6 * 1500^2
  EXPECT_EQ(h.layout, RotorLayout::plus);
  // The default-constructed params are the Hummingbird.
  const QuadrotorParams def;
  EXPECT_EQ(def.J, h.J);
  EXPECT_EQ(def.f_max, h.f_max);

  const QuadrotorParams cf = QuadrotorParams::crazyflie();
  EXPECT_NO_THROW(cf.validate());
  EXPECT_NEAR(cf.c, 0.0339130, 1e-7);     // 7.8e-10 / 2.3e-8
  EXPECT_NEAR(cf.f_max, 0.14375, 1e-15);  // 2.3e-8 * 2500^2
  EXPECT_DOUBLE_EQ(cf.J(2, 2), 2.89e-5);
  EXPECT_DOUBLE_EQ(cf.tau_m, 0.072);
  // Both can lift themselves: 4 f_max > m g.
  EXPECT_GT(4.0 * h.f_max, h.mass * h.g);
  EXPECT_GT(4.0 * cf.f_max, cf.mass * cf.g);
}

void expect_rejected(const QuadrotorParams& p, const std::string& field) {
  try {
    p.validate();
    ADD_FAILURE() << "accepted, expected an error naming " << field;
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("QuadrotorParams." + field), std::string::npos) << e.what();
  }
}

TEST(QuadrotorParams, ValidateNamesTheOffendingField) {
  QuadrotorParams p;
  p.mass = 0.0;
  expect_rejected(p, "mass");
  p = {};
  p.d = -0.1;
  expect_rejected(p, "d");
  p = {};
  p.c = std::numeric_limits<double>::quiet_NaN();
  expect_rejected(p, "c");
  p = {};
  p.tau_m = -1e-3;
  expect_rejected(p, "tau_m");
  p = {};
  p.f_max = std::numeric_limits<double>::infinity();
  expect_rejected(p, "f_max");
  p = {};
  p.g = -9.81;
  expect_rejected(p, "g");
  p = {};
  p.linear_drag = -0.1;
  expect_rejected(p, "linear_drag");
  p = {};
  p.J(0, 1) = 1e-3;  // not symmetric
  expect_rejected(p, "J");
  p = {};
  p.J = Vec3(1.0, -1.0, 1.0).asDiagonal();
  expect_rejected(p, "J");
  p = {};
  p.tau_m = 0.0;  // instant motors are allowed
  EXPECT_NO_THROW(p.validate());
}

// ------------------------------------------------------------------ mixing

TEST(Mixer, PlusLayoutIsThePapersMatrix) {
  QuadrotorParams p;
  p.d = 0.2;
  p.c = 0.03;
  Mat4 expected;
  expected << 1, 1, 1, 1,  //
      0.2, 0, -0.2, 0,     //
      0, 0.2, 0, -0.2,     //
      -0.03, 0.03, -0.03, 0.03;
  EXPECT_EQ(mixer_matrix(p), expected);
}

TEST(Mixer, PlusLayoutSignsAndRotorOrder) {
  // From the matrix, rotor by rotor (z up):
  //   +delta on f1: f += delta, M1 += d delta, M3 -= c delta (CCW rotor)
  //   +delta on f2: M2 += d delta, M3 += c delta
  //   +delta on f3: M1 -= d delta, M3 -= c delta
  //   +delta on f4: M2 -= d delta, M3 += c delta
  // so raising f2 and f4 together gives a positive yaw moment and no roll or
  // pitch; raising f1 rolls positively about b1.
  const QuadrotorParams p = QuadrotorParams::hummingbird();
  const double f0 = p.hover_thrust();
  const double delta = 0.1;
  const Wrench base = mix(p, Vec4::Constant(f0));
  EXPECT_NEAR(base.f, p.mass * p.g, 1e-14);
  EXPECT_EQ(base.M, Vec3::Zero());

  const Wrench w1 = mix(p, Vec4(f0 + delta, f0, f0, f0));
  EXPECT_NEAR(w1.M.x(), p.d * delta, 1e-15);
  EXPECT_NEAR(w1.M.y(), 0.0, 1e-15);
  EXPECT_NEAR(w1.M.z(), -p.c * delta, 1e-15);

  const Wrench w24 = mix(p, Vec4(f0, f0 + delta, f0, f0 + delta));
  EXPECT_NEAR(w24.M.x(), 0.0, 1e-15);
  EXPECT_NEAR(w24.M.y(), 0.0, 1e-15);
  EXPECT_NEAR(w24.M.z(), 2.0 * p.c * delta, 1e-15);
  EXPECT_GT(w24.M.z(), 0.0);

  const Wrench w2 = mix(p, Vec4(f0, f0 + delta, f0, f0));
  EXPECT_NEAR(w2.M.y(), p.d * delta, 1e-15);
  const Wrench w3 = mix(p, Vec4(f0, f0, f0 + delta, f0));
  EXPECT_NEAR(w3.M.x(), -p.d * delta, 1e-15);
  const Wrench w4 = mix(p, Vec4(f0, f0, f0, f0 + delta));
  EXPECT_NEAR(w4.M.y(), -p.d * delta, 1e-15);
}

TEST(Mixer, ColumnsAreRotorPositionCrossThrustPlusSpinDrag) {
  // Independent oracle: column i of the matrix is (1, r_i x e3 + spin_i c e3)
  // for the documented rotor positions r_i and spins (RotorLayout), since a
  // unit thrust at r_i along b3 gives the moment r_i x e3 and a reaction yaw
  // of -c (CCW, rotors 1 and 3) or +c (CW, rotors 2 and 4).
  QuadrotorParams p;
  p.d = 0.3;
  p.c = 0.05;
  const double s = p.d / std::sqrt(2.0);
  const Vec3 plus_pos[4] = {{0, p.d, 0}, {-p.d, 0, 0}, {0, -p.d, 0}, {p.d, 0, 0}};
  const Vec3 x_pos[4] = {{s, s, 0}, {-s, s, 0}, {-s, -s, 0}, {s, -s, 0}};
  const double spin_drag[4] = {-1.0, 1.0, -1.0, 1.0};
  for (const RotorLayout layout : {RotorLayout::plus, RotorLayout::x}) {
    p.layout = layout;
    const Mat4 A = mixer_matrix(p);
    for (int i = 0; i < 4; ++i) {
      const Vec3 r = layout == RotorLayout::plus ? plus_pos[i] : x_pos[i];
      const Vec3 m = r.cross(Vec3::UnitZ()) + spin_drag[i] * p.c * Vec3::UnitZ();
      EXPECT_EQ(A(0, i), 1.0);
      EXPECT_NEAR(A(1, i), m.x(), 1e-15) << "layout " << int(layout) << " rotor " << i + 1;
      EXPECT_NEAR(A(2, i), m.y(), 1e-15) << "layout " << int(layout) << " rotor " << i + 1;
      EXPECT_NEAR(A(3, i), m.z(), 1e-15) << "layout " << int(layout) << " rotor " << i + 1;
    }
  }
}

TEST(Mixer, XLayoutMatrix) {
  // Derived in RotorLayout: rows (1 1 1 1), s (1 1 -1 -1), s (-1 1 1 -1),
  // c (-1 1 -1 1), s = d / sqrt(2).
  QuadrotorParams p;
  p.layout = RotorLayout::x;
  p.d = std::sqrt(2.0) * 0.1;  // s = 0.1 (to rounding)
  p.c = 0.02;
  Mat4 expected;
  expected << 1, 1, 1, 1,  //
      0.1, 0.1, -0.1, -0.1,  //
      -0.1, 0.1, 0.1, -0.1,  //
      -0.02, 0.02, -0.02, 0.02;
  EXPECT_LT((mixer_matrix(p) - expected).cwiseAbs().maxCoeff(), 1e-16);
}

TEST(Mixer, UnmixInvertsMixForBothLayouts) {
  // Oracle: unmix(mix(x)) = x and mix(unmix(w)) = w, and unmix agrees with a
  // general-purpose LU inverse of the matrix.
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (const RotorLayout layout : {RotorLayout::plus, RotorLayout::x}) {
    for (const QuadrotorParams& base : {QuadrotorParams::hummingbird(), QuadrotorParams::crazyflie()}) {
      QuadrotorParams p = base;
      p.layout = layout;
      const Mat4 A_inv = mixer_matrix(p).inverse();
      for (int n = 0; n < 200; ++n) {
        const Vec4 x(u(rng), u(rng), u(rng), u(rng));
        const Wrench w = mix(p, x);
        const Vec4 back = unmix(p, w.f, w.M);
        EXPECT_LT((back - x).cwiseAbs().maxCoeff(), 1e-14);
        const Vec4 wv(w.f, w.M.x(), w.M.y(), w.M.z());
        EXPECT_LT((A_inv * wv - back).cwiseAbs().maxCoeff(), 1e-12);
      }
    }
  }
}

TEST(Mixer, CustomLayoutIsRotorPositionCrossThrustPlusDirectionDrag) {
  // RotorPy's Crazyflie (crazyflie_params.py): r1 (+s, +s), r2 (+s, -s),
  // r3 (-s, -s), r4 (-s, +s), s = 0.043 / sqrt 2, rotor_directions
  // (1, -1, 1, -1): column i = (1, r_i x e3 + dir_i c e3).
  const QuadrotorParams p = QuadrotorParams::crazyflie_rotorpy();
  ASSERT_NO_THROW(p.validate());
  EXPECT_EQ(p.layout, RotorLayout::custom);
  EXPECT_EQ(p.lag, MotorLag::rotor_speed);
  EXPECT_EQ(p.k_eta, 2.3e-8);
  const double s = 0.043 * 0.70710678118;
  const Vec3 pos[4] = {{s, s, 0}, {s, -s, 0}, {-s, -s, 0}, {-s, s, 0}};
  const double dir[4] = {1.0, -1.0, 1.0, -1.0};
  const Mat4 A = mixer_matrix(p);
  for (int i = 0; i < 4; ++i) {
    const Vec3 m = pos[i].cross(Vec3::UnitZ()) + dir[i] * p.c * Vec3::UnitZ();
    EXPECT_EQ(A(0, i), 1.0);
    EXPECT_EQ(A(1, i), m.x()) << i;
    EXPECT_EQ(A(2, i), m.y()) << i;
    EXPECT_EQ(A(3, i), m.z()) << i;
  }
  // unmix inverts mix; the geometry reads back
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(0.0, 0.1);
  for (int n = 0; n < 100; ++n) {
    const Vec4 x(u(rng), u(rng), u(rng), u(rng));
    const Wrench w = mix(p, x);
    EXPECT_LT((unmix(p, w.f, w.M) - x).cwiseAbs().maxCoeff(), 1e-15);
  }
  EXPECT_EQ(rotor_geometry(p).directions, Vec4(1, -1, 1, -1));
  // hover speed sqrt(m g / (4 k_eta)) = sqrt(0.2943 / 4 / 2.3e-8) = 1788.55 rad/s
  EXPECT_NEAR(rotor_speeds(p, Vec4::Constant(p.hover_thrust()))(0), 1788.5505, 1e-3);
  const Vec4 f = thrusts_from_rotor_speeds(p, Vec4(2500, 0, -1, 1000));  // k_eta w^2, negative speeds as 0
  EXPECT_NEAR(f(0), 0.14375, 1e-16);
  EXPECT_EQ(f(1), 0.0);
  EXPECT_EQ(f(2), 0.0);
  EXPECT_NEAR(f(3), 0.023, 1e-17);
}

TEST(QuadrotorParams, CustomRotorsThatCannotHoverAreRefused) {
  QuadrotorParams p = QuadrotorParams::hummingbird();
  p.layout = RotorLayout::custom;
  p.rotors.positions << 0.1, 0.1, 0, 0.2, 0.1, 0, 0.2, -0.1, 0, 0.1, -0.1, 0;  // all ahead of the CoM
  EXPECT_THROW(p.validate(), InputError);
  p.rotors.positions << 0.1, 0, 0, -0.1, 0, 0, 0.2, 0, 0, -0.2, 0, 0;  // on one line: no roll moment
  EXPECT_THROW(p.validate(), InputError);
  p.rotors = rotor_geometry(QuadrotorParams::hummingbird());
  EXPECT_NO_THROW(p.validate());
  p.rotors.directions(2) = 0.5;
  EXPECT_THROW(p.validate(), InputError);
  p.rotors.directions(2) = -1.0;
  p.k_eta = 0.0;
  EXPECT_THROW(p.validate(), InputError);
}

// ---------------------------------------------------------- rigid body

TEST(Step, HoverThrustHoldsTheVehicleStill) {
  // Given m g / 4 on every rotor (already at that thrust, so tau_m plays no
  // part): f = m g, M = 0, qdd = 0 exactly up to rounding.
  for (const QuadrotorParams& p : {QuadrotorParams::hummingbird(), QuadrotorParams::crazyflie()}) {
    const Vec3 q0(1.0, -2.0, 3.0);
    QuadrotorState s = hover_state(p, q0);
    const Vec4 cmd = Vec4::Constant(p.hover_thrust());
    for (int k = 0; k < 10000; ++k) {  // 10 s at 1 kHz
      const StepStatus st = step(p, s, cmd, kDt);
      ASSERT_FALSE(st.saturated());
    }
    EXPECT_LT((s.position - q0).norm(), 1e-9);
    EXPECT_LT(s.velocity.norm(), 1e-9);
    EXPECT_LT((s.R - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-15);
    EXPECT_EQ(s.Omega, Vec3::Zero());
  }
}

TEST(Step, FivePercentExtraThrustClimbsHalfAGTimesT2) {
  // Each rotor at 1.05 m g / 4: qdd_z = (1.05 m g - m g) / m = 0.05 g, so
  // z(1 s) = 0.5 * 0.05 * 9.81 * 1^2 = 0.24525 m. RK4 is exact on a
  // constant acceleration; only rounding remains.
  const QuadrotorParams p = QuadrotorParams::hummingbird();
  QuadrotorState s = hover_state(p, Vec3::Zero());
  const Vec4 cmd = Vec4::Constant(1.05 * p.mass * p.g / 4.0);
  s.rotor_thrusts = cmd;
  for (int k = 0; k < 1000; ++k) step(p, s, cmd, kDt);
  EXPECT_NEAR(s.position.z(), 0.24525, 1e-9);
  EXPECT_NEAR(s.velocity.z(), 0.05 * 9.81, 1e-9);
  EXPECT_EQ(s.position.x(), 0.0);
  EXPECT_EQ(s.position.y(), 0.0);
}

TEST(Step, FreeFallAndLinearDrag) {
  // Zero thrust: z(t) = -g t^2 / 2 (exact under RK4).
  QuadrotorParams p = QuadrotorParams::hummingbird();
  QuadrotorState s = hover_state(p, Vec3::Zero());
  s.rotor_thrusts.setZero();
  for (int k = 0; k < 500; ++k) step(p, s, Vec4::Zero(), kDt);
  EXPECT_NEAR(s.position.z(), -0.5 * 9.81 * 0.25, 1e-12);

  // g = 0, zero thrust, drag k: m vdot = -k v, so v(t) = v0 exp(-k t / m) and
  // x(t) = v0 m / k (1 - exp(-k t / m)). RK4 with h k / m = 2e-3 is accurate
  // to ~(2e-3)^4 per unit time.
  p.g = 0.0;
  p.linear_drag = 1.0;  // k / m = 2 /s
  s = hover_state(p, Vec3::Zero());
  s.rotor_thrusts.setZero();
  s.velocity = Vec3(3.0, 0.0, 0.0);
  for (int k = 0; k < 1000; ++k) step(p, s, Vec4::Zero(), kDt);
  EXPECT_NEAR(s.velocity.x(), 3.0 * std::exp(-2.0), 1e-11);
  EXPECT_NEAR(s.position.x(), 1.5 * (1.0 - std::exp(-2.0)), 1e-11);
}

TEST(Step, SteadySpinAboutAPrincipalAxisIsARotationAboutIt) {
  // Omega = w e3 with J diagonal: Omega x J Omega = 0, Omega stays constant
  // and R(t) = Rz(w t) exactly. RK4 on Rdot = R hat(Omega) plus the polar
  // projection: error ~ t (h w)^4 / 120 per radian, tiny.
  const QuadrotorParams p = QuadrotorParams::hummingbird();
  QuadrotorState s = hover_state(p, Vec3::Zero());
  const double w = 10.0;
  s.Omega = Vec3(0.0, 0.0, w);
  const Vec4 cmd = Vec4::Constant(p.hover_thrust());
  for (int k = 0; k < 1000; ++k) step(p, s, cmd, kDt);
  const Mat3 expected = Eigen::AngleAxisd(w * 1.0, Vec3::UnitZ()).toRotationMatrix();
  EXPECT_LT((s.R - expected).cwiseAbs().maxCoeff(), 1e-9);
  EXPECT_EQ(s.Omega, Vec3(0.0, 0.0, w));
}

TEST(Step, TorqueFreeSpinConservesEnergyAndAngularMomentum) {
  // An asymmetric body (three distinct principal moments) spinning at
  // 10 rad/s about a generic axis, equal rotor thrusts so M = 0 exactly
  // (every row of the matrix but the first sums +-x pairs). Invariants of
  // Euler's equations: T = Omega . J Omega / 2 and |J Omega|; the world
  // angular momentum R J Omega is conserved as a vector.
  QuadrotorParams p = QuadrotorParams::hummingbird();
  p.J = Vec3(0.010, 0.020, 0.025).asDiagonal();
  QuadrotorState s = hover_state(p, Vec3::Zero());
  s.Omega = 10.0 * Vec3(1.0, 2.0, 3.0).normalized();
  const Vec4 cmd = Vec4::Constant(p.hover_thrust());
  ASSERT_EQ(mix(p, cmd).M, Vec3::Zero());

  const double T0 = 0.5 * s.Omega.dot(p.J * s.Omega);
  const double L0 = (p.J * s.Omega).norm();
  const Vec3 Lw0 = s.R * p.J * s.Omega;
  double worst_orth = 0.0;
  double worst_T = 0.0;
  double worst_L = 0.0;
  for (int k = 0; k < 10000; ++k) {  // 10 s at 1 kHz
    step(p, s, cmd, kDt);
    worst_orth = std::max(worst_orth, orthonormality_error(s.R));
    worst_T = std::max(worst_T, std::abs(0.5 * s.Omega.dot(p.J * s.Omega) - T0) / T0);
    worst_L = std::max(worst_L, std::abs((p.J * s.Omega).norm() - L0) / L0);
  }
  EXPECT_LT(worst_T, 1e-7);
  EXPECT_LT(worst_L, 1e-7);
  EXPECT_LT(worst_orth, 1e-12);
  EXPECT_GT(s.R.determinant(), 0.0);
  EXPECT_LT((s.R * p.J * s.Omega - Lw0).norm() / Lw0.norm(), 1e-6);
  // The spin is not trivial: Omega moved in the body frame.
  EXPECT_GT((s.Omega - 10.0 * Vec3(1.0, 2.0, 3.0).normalized()).norm(), 1.0);
}

// ------------------------------------------------------------ rotors

TEST(Step, MotorLagReachesOneMinusInverseEAtTau) {
  // tau fdot = f_cmd - f from 0 to a step f_cmd: f(t) = f_cmd (1 - e^{-t/tau}).
  // The exact discretisation composes: after k steps 1 - (e^{-dt/tau})^k,
  // so at t = tau = 5 dt, f = f_cmd (1 - e^-1) up to rounding.
  QuadrotorParams p = QuadrotorParams::hummingbird();  // tau_m = 5 ms
  QuadrotorState s = hover_state(p, Vec3(0, 0, 100));
  s.rotor_thrusts.setZero();
  const double f_cmd = 3.0;
  for (int k = 0; k < 5; ++k) step(p, s, Vec4::Constant(f_cmd), kDt);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(s.rotor_thrusts(i), f_cmd * (1.0 - std::exp(-1.0)), 1e-12);

  // Not a multiple of dt: 7 steps of 0.3 ms with tau = 0.5 ms.
  p.tau_m = 5e-4;
  s.rotor_thrusts.setZero();
  for (int k = 0; k < 7; ++k) step(p, s, Vec4::Constant(f_cmd), 3e-4);
  EXPECT_NEAR(s.rotor_thrusts(0), f_cmd * (1.0 - std::exp(-7.0 * 3e-4 / 5e-4)), 1e-12);

  // tau_m = 0: the command is applied at once.
  p.tau_m = 0.0;
  s.rotor_thrusts = Vec4(0.1, 0.2, 0.3, 0.4);
  step(p, s, Vec4(1.1, 1.2, 1.3, 1.4), kDt);
  EXPECT_EQ(s.rotor_thrusts, Vec4(1.1, 1.2, 1.3, 1.4));
}

TEST(Step, TiltedFlightUnderLaggedThrustMatchesTheClosedForm) {
  // Omega = 0 and four equal thrusts give M = 0 at every instant (each
  // moment row of either matrix sums to zero), so R stays R0 and
  //   m vdot = F_tot(s) R0 e3 - m g e3,
  // with, per rotor (command c, start f0, e(s) = exp(-s/tau)):
  //   thrust lag:  f(s) = c + (f0 - c) e(s),
  //     int_0^t f = c t + (f0 - c) tau (1 - e(t)),
  //     int_0^t int_0^u f = c t^2/2 + (f0 - c) tau (t - tau (1 - e(t)));
  //   speed lag:   sqrt f(s) = A + B e(s), A = sqrt c, B = sqrt f0 - A,
  //     f = A^2 + 2 A B e + B^2 e^2, integrated term by term (e^2 = exp(-2s/tau)).
  // Then v(t) = v0 + 4 F1(t) R0 e3 / m - g t e3, q(t) = q0 + v0 t + 4 G1(t) R0 e3 / m - g t^2/2 e3.
  // The step takes the lag at the RK4 stages with the midpoint thrust that
  // integrates the rotor impulse exactly, so v matches to rounding and q to
  // RK4's position quadrature (4e-10 m at 1 kHz); holding the end-of-step
  // thrust over the step would be off by ~|df| dt / (2 m) ~ 1e-3 m/s.
  const Mat3 R0 = Eigen::AngleAxisd(0.4, Vec3(1.0, -2.0, 0.5).normalized()).toRotationMatrix();
  for (const MotorLag lag : {MotorLag::thrust, MotorLag::rotor_speed}) {
    for (const double tau : {0.0, 0.005, 0.072}) {
      QuadrotorParams p = QuadrotorParams::hummingbird();
      p.tau_m = tau;
      p.lag = lag;
      QuadrotorState s;
      s.position = Vec3(0.3, -0.2, 1.0);
      s.velocity = Vec3(0.5, 0.1, -0.3);
      s.R = R0;
      const double f0 = 0.6 * p.hover_thrust(), c = 1.3 * p.hover_thrust();
      s.rotor_thrusts = Vec4::Constant(f0);
      const QuadrotorState start = s;
      const double t = 1.0;
      for (int k = 0; k < 1000; ++k) step(p, s, Vec4::Constant(c), kDt);
      double F1 = c * t, G1 = 0.5 * c * t * t;  // tau = 0: the command at once
      if (tau > 0.0) {
        const double e1 = std::exp(-t / tau), e2 = std::exp(-2.0 * t / tau);
        if (lag == MotorLag::thrust) {
          F1 = c * t + (f0 - c) * tau * (1.0 - e1);
          G1 = 0.5 * c * t * t + (f0 - c) * tau * (t - tau * (1.0 - e1));
        } else {
          const double A = std::sqrt(c), B = std::sqrt(f0) - A;
          F1 = A * A * t + 2.0 * A * B * tau * (1.0 - e1) + B * B * 0.5 * tau * (1.0 - e2);
          G1 = 0.5 * A * A * t * t + 2.0 * A * B * tau * (t - tau * (1.0 - e1)) +
               B * B * 0.5 * tau * (t - 0.5 * tau * (1.0 - e2));
        }
      }
      const Vec3 b3 = R0.col(2), e3 = Vec3::UnitZ();
      const Vec3 v = start.velocity + 4.0 * F1 / p.mass * b3 - p.g * t * e3;
      const Vec3 q = start.position + start.velocity * t + 4.0 * G1 / p.mass * b3 - 0.5 * p.g * t * t * e3;
      const std::string what = std::string(lag == MotorLag::thrust ? "thrust" : "rotor_speed") +
                               " lag, tau_m = " + std::to_string(tau);
      EXPECT_LT((s.velocity - v).norm(), 1e-10) << what;
      EXPECT_LT((s.position - q).norm(), 1e-9) << what;  // measured <= 4e-10
      EXPECT_LT((s.R - R0).cwiseAbs().maxCoeff(), 1e-14) << what;
      EXPECT_EQ(s.Omega, Vec3::Zero()) << what;
      // The rotor state is the exact lag at t = 1 s.
      const double f_end = tau == 0.0 ? c
                           : lag == MotorLag::thrust
                               ? c + (f0 - c) * std::exp(-t / tau)
                               : std::pow(std::sqrt(c) + (std::sqrt(f0) - std::sqrt(c)) * std::exp(-t / tau), 2);
      EXPECT_NEAR(s.rotor_thrusts(0), f_end, 1e-12) << what;
    }
  }
}

TEST(Step, CommandsAreClampedToZeroAndFmax) {
  QuadrotorParams p = QuadrotorParams::crazyflie();
  p.tau_m = 0.0;
  QuadrotorState s = hover_state(p, Vec3::Zero());
  const Vec4 cmd(-1.0, std::numeric_limits<double>::quiet_NaN(), 2.0 * p.f_max, 0.5 * p.f_max);
  const StepStatus st = step(p, s, cmd, kDt);
  EXPECT_EQ(s.rotor_thrusts, Vec4(0.0, 0.0, p.f_max, 0.5 * p.f_max));
  EXPECT_EQ(st.clamped_low, 0b0011);
  EXPECT_EQ(st.clamped_high, 0b0100);
  EXPECT_TRUE(st.saturated());
  EXPECT_TRUE(s.position.allFinite() && s.R.allFinite() && s.Omega.allFinite());
  // Exactly 0 and exactly f_max are inside the range, not clamps.
  const StepStatus edge = step(p, s, Vec4(0.0, p.f_max, 0.0, p.f_max), kDt);
  EXPECT_FALSE(edge.saturated());
}

}  // namespace
}  // namespace perimeter::dynamics
