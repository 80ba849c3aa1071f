// SPDX-License-Identifier: MIT
#include "perimeter/dynamics/se3_controller.hpp"

#include <cmath>
#include <complex>
#include <utility>
#include <cstdio>
#include <random>
#include <vector>
#include <string>

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include "perimeter/core/error.hpp"

namespace perimeter::dynamics {
namespace {

constexpr double kPi = 3.14159265358979323846;

Mat3 rot(double angle, const Vec3& axis) {
  return Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
}

bool all_finite(const Se3Output& o) {
  return std::isfinite(o.f) && o.M.allFinite() && o.R_d.allFinite() && o.e_R.allFinite() &&
         o.e_Omega.allFinite() && o.F.allFinite();
}

// ------------------------------------------------------------------ gains

TEST(Se3Gains, DesignFollowsTheLinearisedLoops) {
  // Hummingbird: m = 0.5, J = (3.65e-3 + 3.68e-3)/2 = 3.665e-3, tau = 0.005,
  // w_q = 4, z_q = 0.9, w_R = 25, z_R = 0.9, p = 1/0.005 - 2*0.9*25 = 155:
  //   k_q = m w_q^2 = 8,  k_v = 2 z_q w_q m = 3.6,
  //   k_R = 2 J tau w^2 p = 2 * 3.665e-3 * 0.005 * 625 * 155 = 3.55046875,
  //   k_Omega = J tau (w^2 + 2 z w p) = 3.665e-3 * 0.005 * 7600 = 0.13927.
  const Se3ControllerParams k = Se3ControllerParams::hummingbird();
  EXPECT_NEAR(k.k_q, 8.0, 1e-12);
  EXPECT_NEAR(k.k_v, 3.6, 1e-12);
  EXPECT_NEAR(k.k_R, 3.55046875, 1e-12);
  EXPECT_NEAR(k.k_Omega, 0.13927, 1e-12);
  const Se3ControllerParams def;  // defaults are the Hummingbird gains
  EXPECT_NEAR(def.k_R, k.k_R, 1e-12);
  EXPECT_NEAR(def.k_Omega, k.k_Omega, 1e-12);
  EXPECT_NEAR(def.k_q, k.k_q, 1e-12);
  EXPECT_NEAR(def.k_v, k.k_v, 1e-12);

  // tau_m = 0: the plain second-order design k_R = 2 J w^2 = 4.58125,
  // k_Omega = 2 z w J = 0.164925.
  QuadrotorParams instant = QuadrotorParams::hummingbird();
  instant.tau_m = 0.0;
  const Se3ControllerParams k0 = design_gains(instant, Se3GainDesign::hummingbird());
  EXPECT_NEAR(k0.k_R, 4.58125, 1e-12);
  EXPECT_NEAR(k0.k_Omega, 0.164925, 1e-12);
}

TEST(Se3Gains, AttitudePolesLandWhereDesigned) {
  // Oracle: the characteristic polynomial of one linearised attitude axis,
  //   P(s) = tau J s^3 + J s^2 + k_Omega s + k_R / 2,
  // vanishes at the designed poles s = -p and s = w (-z +- i sqrt(1 - z^2)).
  for (const auto& [vehicle, design] :
       {std::pair{QuadrotorParams::hummingbird(), Se3GainDesign::hummingbird()},
        std::pair{QuadrotorParams::crazyflie(), Se3GainDesign::crazyflie()}}) {
    const Se3ControllerParams k = design_gains(vehicle, design);
    const double J = 0.5 * (vehicle.J(0, 0) + vehicle.J(1, 1));
    const double tau = vehicle.tau_m;
    const auto P = [&](std::complex<double> s) {
      return tau * J * s * s * s + J * s * s + k.k_Omega * s + 0.5 * k.k_R;
    };
    const double w = design.omega_R;
    const double z = design.zeta_R;
    const double p = 1.0 / tau - 2.0 * z * w;
    const double scale = J * w * w;  // size of the terms
    EXPECT_LT(std::abs(P({-p, 0.0})), 1e-12 * scale);
    EXPECT_LT(std::abs(P({-z * w, w * std::sqrt(1.0 - z * z)})), 1e-12 * scale);
  }
  // Crazyflie numbers: p = 1/0.072 - 2 * 0.7 * 6 = 5.48889 rad/s, all poles
  // in the left half plane with damping >= 0.7.
  const Se3ControllerParams c = Se3ControllerParams::crazyflie();
  EXPECT_NEAR(c.k_q, 0.03 * 1.44, 1e-15);
  EXPECT_NEAR(c.k_v, 2.0 * 1.2 * 0.03, 1e-15);
}

TEST(Se3Gains, ValidateNamesTheField) {
  Se3ControllerParams k;
  k.k_Omega = -1.0;
  try {
    k.validate();
    ADD_FAILURE();
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("k_Omega"), std::string::npos) << e.what();
  }
  Se3GainDesign d;
  d.zeta_R = 0.0;
  EXPECT_THROW(design_gains(QuadrotorParams::hummingbird(), d), InputError);
  // Infeasible with the Crazyflie's 72 ms motors: 2 * 1 * 10 > 1/0.072.
  EXPECT_THROW(design_gains(QuadrotorParams::crazyflie(), Se3GainDesign{1.0, 1.0, 10.0, 1.0}), InputError);
  QuadrotorParams bad;
  bad.mass = -1.0;
  EXPECT_THROW(Se3Controller(bad, Se3ControllerParams{}), InputError);
}

// ---------------------------------------------------------- eq. (9) values

TEST(Se3Controller, HoverAtTheTargetAsksForWeightAndNoMoment) {
  // e_q = e_v = 0, qddot_d = 0: F = m g e3, r3 = e3, r2 = e3 x e1 = e2,
  // r1 = e2 x e3 = e1, so R_d = I = R, e_R = 0, e_Omega = 0, M = 0, f = m g.
  const QuadrotorParams p = QuadrotorParams::hummingbird();
  const Se3Controller ctrl(p, Se3ControllerParams::hummingbird());
  const QuadrotorState s = hover_state(p, Vec3(1, 2, 3));
  DesiredState d;
  d.q_d = Vec3(1, 2, 3);
  Se3Output out;
  ctrl.compute(s, d, out);
  EXPECT_NEAR(out.f, p.mass * p.g, 1e-15);
  EXPECT_EQ(out.M, Vec3::Zero());
  EXPECT_LT((out.R_d - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-16);
  EXPECT_EQ(out.status, kSe3Ok);
  const Vec4 cmd = ctrl.rotor_commands(out);
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(cmd(i), p.hover_thrust(), 1e-15);
}

TEST(Se3Controller, TiltedVehicleProjectsTheForceOnItsThrustAxis) {
  // R = Rx(theta), target reached: F = m g e3, f = F . R e3 = m g cos(theta);
  // R_d = I, R_d^T R = Rx(theta): e_R = sin(theta/2) e1 (see attitude_error).
  const QuadrotorParams p = QuadrotorParams::hummingbird();
  const Se3ControllerParams k = Se3ControllerParams::hummingbird();
  const Se3Controller ctrl(p, k);
  QuadrotorState s = hover_state(p, Vec3::Zero());
  const double theta = 0.3;
  s.R = rot(theta, Vec3::UnitX());
  Se3Output out;
  ctrl.compute(s, DesiredState{}, out);
  EXPECT_NEAR(out.f, p.mass * p.g * std::cos(theta), 1e-14);
  EXPECT_LT((out.e_R - std::sin(theta / 2) * Vec3::UnitX()).norm(), 1e-15);
  EXPECT_LT((out.M - (-k.k_R * std::sin(theta / 2) * Vec3::UnitX())).norm(), 1e-15);
}

TEST(Se3Controller, PositionErrorTiltsTheDesiredThrustBack) {
  // Vehicle 0.1 m ahead in x: F = (-0.1 k_q, 0, m g), r3 = F/|F|;
  // r3 x e1 = (0, r3z, 0) so r2 = e2, r1 = e2 x r3 = (r3z, 0, -r3x).
  const QuadrotorParams p = QuadrotorParams::hummingbird();
  const Se3ControllerParams k = Se3ControllerParams::hummingbird();
  const Se3Controller ctrl(p, k);
  QuadrotorState s = hover_state(p, Vec3(0.1, 0, 0));
  Se3Output out;
  ctrl.compute(s, DesiredState{}, out);
  const Vec3 F(-0.1 * k.k_q, 0.0, p.mass * p.g);
  const Vec3 r3 = F / F.norm();
  EXPECT_LT((out.F - F).norm(), 1e-14);
  EXPECT_LT((out.R_d.col(2) - r3).norm(), 1e-15);
  EXPECT_LT((out.R_d.col(1) - Vec3::UnitY()).norm(), 1e-15);
  EXPECT_LT((out.R_d.col(0) - Vec3(r3.z(), 0.0, -r3.x())).norm(), 1e-15);
  EXPECT_NEAR(out.f, p.mass * p.g, 1e-14);  // F . e3
  // r3 = (-sin a, 0, cos a) with tan a = 0.1 k_q / (m g), so R_d = Ry(-a)
  // (thrust tilted towards -x); with R = I, R_d^T R = Ry(a) and
  // e_R = sin(a/2) e2, hence M2 = -k_R sin(a/2) < 0 turns b3 towards -x.
  const double a = std::atan2(0.1 * k.k_q, p.mass * p.g);
  EXPECT_LT((out.e_R - std::sin(a / 2) * Vec3::UnitY()).norm(), 1e-14);
  EXPECT_LT(out.M.y(), 0.0);  // pitch towards -x
}

TEST(AttitudeError, IsSineOfHalfTheAngleAlongTheAxis) {
  // With R_d^T R = exp(theta hat(a)): R_d^T R - R^T R_d = 2 sin(theta) hat(a),
  // 1 + tr = 2 + 2 cos(theta) = 4 cos^2(theta/2), so
  // e_R = 2 sin(theta) a / (4 cos(theta/2)) = sin(theta/2) a. Seeded loop over
  // random R_d and relative rotations up to 179.99 degrees.
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  std::uniform_real_distribution<double> ang(0.0, kPi - 2e-4);
  for (int n = 0; n < 1000; ++n) {
    const Mat3 R_d = rot(3.0 * u(rng), Vec3(u(rng), u(rng), u(rng)));
    const Vec3 a = Vec3(u(rng), u(rng), u(rng)).normalized();
    const double theta = ang(rng);
    const Mat3 R = R_d * rot(theta, a);
    bool inverted = true;
    const Vec3 e = attitude_error(R, R_d, inverted);
    EXPECT_FALSE(inverted);
    EXPECT_LT((e - std::sin(theta / 2) * a).norm(), 1e-11) << "theta " << theta;
  }
}

TEST(AttitudeError, ExactInversionGivesTheUnitAxisWithoutNaN) {
  // R = Rx(pi), R_d = I: 1 + tr = 0 and the numerator is 0, a 0/0. The
  // documented output is the rotation axis (+-e1, here +e1: largest component
  // positive) with |e_R| = sin(pi/2) = 1.
  bool inverted = false;
  const Mat3 R = Vec3(1.0, -1.0, -1.0).asDiagonal();
  const Vec3 e = attitude_error(R, Mat3::Identity(), inverted);
  EXPECT_TRUE(inverted);
  EXPECT_LT((e - Vec3::UnitX()).norm(), 1e-15);
  // Just short of pi about a generic axis (inside the guard band): the axis
  // keeps the sign of the numerator, so e_R is continuous with the formula.
  const Vec3 a = Vec3(1.0, -2.0, 0.5).normalized();
  const double theta = kPi - 1e-6;
  const Vec3 e2 = attitude_error(rot(theta, a), Mat3::Identity(), inverted);
  EXPECT_TRUE(inverted);
  EXPECT_LT((e2 - std::sin(theta / 2) * a).norm(), 1e-9);
  const Vec3 e3 = attitude_error(rot(-theta, a), Mat3::Identity(), inverted);
  EXPECT_LT((e3 + std::sin(theta / 2) * a).norm(), 1e-9);
}

TEST(Se3Controller, AngularRateErrorRotatesOmegaDIntoTheBodyFrame) {
  // Target reached so R_d = I; R = Rz(90 deg), Omega = 0, Omega_d = e1:
  //   e_Omega = Omega - R^T R_d Omega_d = -Rz(-90) e1 = -(0, -1, 0) = (0, 1, 0),
  // while the plain difference Omega - Omega_d would be (-1, 0, 0).
  // And e_R = sin(45 deg) e3.
  const QuadrotorParams p = QuadrotorParams::hummingbird();
  const Se3ControllerParams k = Se3ControllerParams::hummingbird();
  const Se3Controller ctrl(p, k);
  QuadrotorState s = hover_state(p, Vec3::Zero());
  s.R = rot(kPi / 2, Vec3::UnitZ());
  DesiredState d;
  d.Omega_d = Vec3::UnitX();
  Se3Output out;
  ctrl.compute(s, d, out);
  EXPECT_LT((out.R_d - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_LT((out.e_Omega - Vec3(0.0, 1.0, 0.0)).norm(), 1e-15);
  EXPECT_GT((out.e_Omega - (s.Omega - d.Omega_d)).norm(), 1.0);
  EXPECT_LT((out.e_R - std::sqrt(0.5) * Vec3::UnitZ()).norm(), 1e-15);
  const Vec3 M = -k.k_R * out.e_R - k.k_Omega * Vec3(0.0, 1.0, 0.0);  // Omega = 0: no gyro term
  EXPECT_LT((out.M - M).norm(), 1e-15);
}

TEST(Se3Controller, GyroscopicTermCancelsOmegaCrossJOmega) {
  // R = R_d = I and Omega = Omega_d = (1, 2, 3): e_R = 0, e_Omega = 0, so
  // M = Omega x J Omega. With J = diag(3.65, 3.68, 7.03) e-3:
  //   J Omega = (3.65, 7.36, 21.09) e-3,
  //   Omega x J Omega = (2*21.09 - 3*7.36, 3*3.65 - 1*21.09, 1*7.36 - 2*3.65) e-3
  //                   = (20.10, -10.14, 0.06) e-3 N m.
  const QuadrotorParams p = QuadrotorParams::hummingbird();
  const Se3Controller ctrl(p, Se3ControllerParams::hummingbird());
  QuadrotorState s = hover_state(p, Vec3::Zero());
  s.Omega = Vec3(1.0, 2.0, 3.0);
  DesiredState d;
  d.Omega_d = s.Omega;
  Se3Output out;
  ctrl.compute(s, d, out);
  EXPECT_EQ(out.e_R, Vec3::Zero());
  EXPECT_LT(out.e_Omega.norm(), 1e-15);
  EXPECT_LT((out.M - Vec3(20.10e-3, -10.14e-3, 0.06e-3)).norm(), 1e-15);
}

// ------------------------------------------------------------- singular cases

TEST(Se3Controller, ZeroForceKeepsTheCurrentThrustAxis) {
  // qddot_d = -g e3 at the target: F = m g e3 + m (-g e3) = 0. Documented:
  // r3 = R e3, f = 0, no NaN.
  const QuadrotorParams p = QuadrotorParams::hummingbird();
  const Se3Controller ctrl(p, Se3ControllerParams::hummingbird());
  QuadrotorState s = hover_state(p, Vec3::Zero());
  s.R = rot(0.4, Vec3(1, 1, 0));
  DesiredState d;
  d.qddot_d = Vec3(0, 0, -p.g);
  Se3Output out;
  ctrl.compute(s, d, out);
  EXPECT_TRUE(all_finite(out));
  EXPECT_TRUE(out.status & kSe3ZeroForce);
  EXPECT_EQ(out.f, 0.0);
  EXPECT_LT((out.R_d.col(2) - s.R.col(2)).norm(), 1e-15);
  EXPECT_LT((out.R_d.transpose() * out.R_d - Mat3::Identity()).cwiseAbs().maxCoeff(), 1e-15);
}

TEST(Se3Controller, ThrustAlongTheHeadingFallsBackToTheCurrentHeading) {
  // qddot_d = (a, 0, -g): F = (m a, 0, 0) is parallel to the psi = 0 heading
  // e1, so r3 x e1 = 0. Documented fallback: heading from R e1; with R = I
  // that is e1 again, so r2 keeps b2: r1 = (e2 x e1)/1 = -e3, r2 = r3 x r1 =
  // e1 x -e3 = e2: R_d = [-e3 e2 e1], a rotation.
  const QuadrotorParams p = QuadrotorParams::hummingbird();
  const Se3Controller ctrl(p, Se3ControllerParams::hummingbird());
  const QuadrotorState s = hover_state(p, Vec3::Zero());
  DesiredState d;
  d.qddot_d = Vec3(2.0, 0.0, -p.g);
  Se3Output out;
  ctrl.compute(s, d, out);
  EXPECT_TRUE(all_finite(out));
  EXPECT_TRUE(out.status & kSe3YawSingular);
  Mat3 expected;
  expected.col(0) = -Vec3::UnitZ();
  expected.col(1) = Vec3::UnitY();
  expected.col(2) = Vec3::UnitX();
  EXPECT_LT((out.R_d - expected).cwiseAbs().maxCoeff(), 1e-15);
  EXPECT_NEAR(out.R_d.determinant(), 1.0, 1e-15);

  // Tilted vehicle: its b1 = R e1 is not along r3 = e1, so r1 is b1
  // projected on the plane normal to e1 (normalised).
  QuadrotorState t = s;
  t.R = rot(0.5, Vec3::UnitY());  // b1 = (cos .5, 0, -sin .5)
  ctrl.compute(t, d, out);
  EXPECT_TRUE(out.status & kSe3YawSingular);
  EXPECT_LT((out.R_d.col(0) - Vec3(0, 0, -1)).norm(), 1e-15);
  EXPECT_NEAR(out.R_d.determinant(), 1.0, 1e-15);
}

TEST(Se3Controller, ExactInversionIsFiniteAndPushesAway) {
  // Vehicle upside down about b1 (R = Rx(pi)), target reached: R_d = I and
  // R_d^T R = Rx(pi), 1 + tr = 0. e_R = e1 (attitude_error), M = -k_R e1,
  // f = m g (e3 . -e3) = -m g.
  const QuadrotorParams p = QuadrotorParams::hummingbird();
  const Se3ControllerParams k = Se3ControllerParams::hummingbird();
  const Se3Controller ctrl(p, k);
  QuadrotorState s = hover_state(p, Vec3::Zero());
  s.R = Vec3(1.0, -1.0, -1.0).asDiagonal();
  Se3Output out;
  ctrl.compute(s, DesiredState{}, out);
  EXPECT_TRUE(all_finite(out));
  EXPECT_TRUE(out.status & kSe3Inverted);
  EXPECT_NEAR(out.f, -p.mass * p.g, 1e-15);
  EXPECT_LT((out.M + k.k_R * Vec3::UnitX()).norm(), 1e-15);
}

// ------------------------------------------------------------- closed loop

struct FlightSummary {
  double final_position_error = 0.0;  // [m]
  double final_speed = 0.0;           // [m/s]
  double final_tilt = 0.0;            // angle between b3 and e3 [rad]
  double max_overshoot = 0.0;         // largest x beyond the target [m] (step runs)
  double lowest = 0.0;                // lowest z relative to the target [m]
  int clamped_steps = 0;              // steps where step() clamped a rotor command
  int thrust_given_up_steps = 0;      // steps where the allocation did not realise f
  int moment_scaled_steps = 0;        // steps where the realised M fell short of M
  double max_rotor = 0.0;
  double min_rotor = 1e300;
};

/// Controller at 1 kHz, vehicle step() at 1 kHz, constant setpoint.
FlightSummary fly(const QuadrotorParams& p, const Se3ControllerParams& k, QuadrotorState s, const DesiredState& d,
                  double duration, Allocation mode) {
  const Se3Controller ctrl(p, k);
  FlightSummary r;
  const int n = static_cast<int>(std::lround(duration / 1e-3));
  Se3Output out;
  for (int i = 0; i < n; ++i) {
    ctrl.compute(s, d, out);
    const Vec4 cmd = ctrl.rotor_commands(out, mode);
    const Wrench realised = mix(p, cmd.cwiseMax(0.0).cwiseMin(p.f_max));
    if (std::abs(realised.f - out.f) > 1e-9 * p.mass * p.g) ++r.thrust_given_up_steps;
    if ((realised.M - out.M).norm() > 1e-9 * out.M.norm() + 1e-15) ++r.moment_scaled_steps;
    const StepStatus st = step(p, s, cmd, 1e-3);
    if (st.saturated()) ++r.clamped_steps;
    r.max_overshoot = std::max(r.max_overshoot, s.position.x() - d.q_d.x());
    r.lowest = std::min(r.lowest, s.position.z() - d.q_d.z());
    r.max_rotor = std::max(r.max_rotor, s.rotor_thrusts.maxCoeff());
    r.min_rotor = std::min(r.min_rotor, s.rotor_thrusts.minCoeff());
  }
  r.final_position_error = (s.position - d.q_d).norm();
  r.final_speed = s.velocity.norm();
  r.final_tilt = std::acos(std::min(1.0, s.R(2, 2)));
  return r;
}

struct Preset {
  const char* name;
  QuadrotorParams vehicle;
  Se3ControllerParams gains;
};

std::vector<Preset> presets() {
  return {{"hummingbird", QuadrotorParams::hummingbird(), Se3ControllerParams::hummingbird()},
          {"crazyflie", QuadrotorParams::crazyflie(), Se3ControllerParams::crazyflie()}};
}

QuadrotorState flipped_170(const QuadrotorParams& p) {
  QuadrotorState s = hover_state(p, Vec3::Zero());
  s.R = rot(170.0 * kPi / 180.0, Vec3(1.0, 1.0, 0.0));
  return s;
}

TEST(Se3ClosedLoop, SmallStepIsWellDamped) {
  // Oracle: the design damping. A 10 cm step with zeta_q >= 0.9 overshoots a
  // second-order loop by exp(-pi zeta / sqrt(1 - zeta^2)) = 0.15 % (0 for
  // zeta = 1); the attitude and motor lags add a little. Require < 1 % of
  // the step, settling to 1e-4 m in 15 s, and no saturation.
  for (const Preset& pr : presets()) {
    for (const Allocation mode : {Allocation::unmix, Allocation::moment_priority}) {
      const FlightSummary r =
          fly(pr.vehicle, pr.gains, hover_state(pr.vehicle, Vec3(-0.1, 0.0, 0.0)), DesiredState{}, 15.0, mode);
      EXPECT_LT(r.max_overshoot, 0.001) << pr.name;
      EXPECT_LT(r.final_position_error, 1e-4) << pr.name;
      EXPECT_EQ(r.clamped_steps, 0) << pr.name;
      EXPECT_EQ(r.thrust_given_up_steps, 0) << pr.name;
    }
  }
}

TEST(Se3ClosedLoop, HummingbirdRecoversFrom170DegreesWithPlainUnmix) {
  // Almost-global attraction (Sec. 5.1): at the target, at rest, 170 degrees
  // from level about a horizontal axis, rotors at hover thrust. The
  // vehicle turns over (the thrust points down at first, so it loses height
  // and step() clamps commands below 0 / above f_max, changing f and M) and
  // comes back to hover. Oracles: the equilibrium (error < 1 cm, level,
  // still), rotor thrusts inside [0, f_max], and saturation having happened.
  const Preset pr = presets()[0];
  const FlightSummary r = fly(pr.vehicle, pr.gains, flipped_170(pr.vehicle), DesiredState{}, 20.0, Allocation::unmix);
  EXPECT_LT(r.final_position_error, 0.01);
  EXPECT_LT(r.final_speed, 0.01);
  EXPECT_LT(r.final_tilt, 1e-3);
  EXPECT_GT(r.clamped_steps, 0);
  EXPECT_GT(r.moment_scaled_steps, 0);
  EXPECT_GE(r.min_rotor, 0.0);
  EXPECT_LE(r.max_rotor, pr.vehicle.f_max);
  std::printf("hummingbird/unmix: final error %.3g m, lowest %.3f m, %d clamped steps\n", r.final_position_error,
              r.lowest, r.clamped_steps);
}

TEST(Se3ClosedLoop, PlainUnmixCannotTurnAnInvertedCrazyflie) {
  // A limitation of exact allocation plus per-rotor clamping, shown by hand:
  // at 170 degrees and the target, F = m g e3, f = m g cos(170 deg) =
  // -0.290 N, so every rotor gets f/4 = -0.0725 N plus its moment share
  // |M_i / (2 d)| <= k_R sin(85 deg) / (sqrt(2) 2 d) = 0.0094 N (e_R splits
  // over b1 and b2). All four commands are negative, step() clamps them to
  // 0, the equal rotor thrusts decay together and give M = 0 exactly: Omega
  // stays 0 and R never changes while the vehicle falls.
  const Preset pr = presets()[1];
  const Se3Controller ctrl(pr.vehicle, pr.gains);
  QuadrotorState s = flipped_170(pr.vehicle);
  const Mat3 R0 = s.R;
  Se3Output out;
  ctrl.compute(s, DesiredState{}, out);
  const Vec4 cmd0 = ctrl.rotor_commands(out);
  EXPECT_NEAR(out.f, pr.vehicle.mass * pr.vehicle.g * std::cos(170.0 * kPi / 180.0), 1e-15);
  EXPECT_LT(cmd0.maxCoeff(), 0.0);
  for (int i = 0; i < 2000; ++i) {
    ctrl.compute(s, DesiredState{}, out);
    const StepStatus st = step(pr.vehicle, s, ctrl.rotor_commands(out), 1e-3);
    ASSERT_EQ(st.clamped_low, 0b1111) << "step " << i;
  }
  EXPECT_EQ(s.Omega, Vec3::Zero());
  EXPECT_EQ(s.R, R0);
  EXPECT_LT(s.position.z(), -15.0);  // about -g t^2 / 2 = -19.6 m less the decaying thrust
}

TEST(Se3ClosedLoop, BothPresetsRecoverFrom170DegreesWithMomentPriority) {
  // As above with Allocation::moment_priority: M is kept, collective thrust
  // given up (f saturates at 0 and f_max), so the vehicle always turns.
  // Oracles: the hover equilibrium to < 1 cm, rotor thrusts inside
  // [0, f_max], and the allocation having given up thrust.
  for (const Preset& pr : presets()) {
    const FlightSummary r =
        fly(pr.vehicle, pr.gains, flipped_170(pr.vehicle), DesiredState{}, 20.0, Allocation::moment_priority);
    EXPECT_LT(r.final_position_error, 0.01) << pr.name;
    EXPECT_LT(r.final_speed, 0.01) << pr.name;
    EXPECT_LT(r.final_tilt, 1e-2) << pr.name;
    EXPECT_GT(r.thrust_given_up_steps, 0) << pr.name;
    EXPECT_EQ(r.clamped_steps, 0) << pr.name;  // the allocation already respects [0, f_max]
    EXPECT_GE(r.min_rotor, 0.0) << pr.name;
    EXPECT_LE(r.max_rotor, pr.vehicle.f_max) << pr.name;
    std::printf("%s/moment_priority: final error %.3g m, lowest %.3f m, %d steps with thrust given up, %d with M "
                "scaled\n",
                pr.name, r.final_position_error, r.lowest, r.thrust_given_up_steps, r.moment_scaled_steps);
  }
}

TEST(Allocation, MomentPriorityKeepsMomentsAndRespectsLimits) {
  // Seeded property loop. Oracles: the commands lie in [0, f_max]; when the
  // moment part fits (spread <= f_max) the realised M equals the requested
  // M; f is realised whenever the plain unmix would have been feasible;
  // otherwise the realised M is parallel to M (scaled down).
  std::mt19937 rng(5);
  int cases[3] = {0, 0, 0};
  for (const RotorLayout layout : {RotorLayout::plus, RotorLayout::x}) {
    QuadrotorParams p = QuadrotorParams::crazyflie();
    p.layout = layout;
    std::uniform_real_distribution<double> uf(-0.3, 0.8);
    std::uniform_real_distribution<double> um(-0.01, 0.01);
    for (int n = 0; n < 2000; ++n) {
      const double f = uf(rng);
      const Vec3 M(um(rng), um(rng), 0.1 * um(rng));
      const Vec4 u = allocate(p, f, M, Allocation::moment_priority);
      ASSERT_GE(u.minCoeff(), 0.0);
      ASSERT_LE(u.maxCoeff(), p.f_max);
      const Wrench w = mix(p, u);
      const Vec4 plain = unmix(p, f, M);
      const Vec4 u_M = unmix(p, 0.0, M);
      if (plain.minCoeff() >= 0.0 && plain.maxCoeff() <= p.f_max) {
        ++cases[0];
        EXPECT_LT((u - plain).cwiseAbs().maxCoeff(), 1e-15);
      } else if (u_M.maxCoeff() - u_M.minCoeff() <= p.f_max) {
        ++cases[1];
        EXPECT_LT((w.M - M).norm(), 1e-15);
      } else {
        ++cases[2];
        EXPECT_LT(w.M.cross(M).norm(), 1e-12 * M.norm() * M.norm());
        EXPECT_GT(w.M.dot(M), 0.0);
        EXPECT_LT(w.M.norm(), M.norm());
      }
    }
  }
  for (const int c : cases) EXPECT_GT(c, 100);  // every branch exercised
}

}  // namespace
}  // namespace perimeter::dynamics
