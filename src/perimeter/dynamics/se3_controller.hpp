// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

#include "perimeter/core/types.hpp"
#include "perimeter/dynamics/quadrotor.hpp"

namespace perimeter::dynamics {

/// Gains of eq. (9). The paper gives no values; the presets come from
/// design_gains() (natural frequency and damping of the linearised loops).
struct Se3ControllerParams {
  double k_q = 8.0;          ///< position gain [N/m]
  double k_v = 3.6;          ///< velocity gain [N s/m]
  double k_R = 3.55046875;   ///< attitude gain [N m] (e_R is dimensionless)
  double k_Omega = 0.13927;  ///< angular-rate gain [N m s/rad]

  /// Throws perimeter::InputError naming the field unless every gain is
  /// finite and > 0.
  void validate() const;

  /// design_gains(QuadrotorParams::hummingbird(), Se3GainDesign::hummingbird()):
  /// k_q = 8, k_v = 3.6, k_R = 3.55046875, k_Omega = 0.13927 (the defaults above).
  static Se3ControllerParams hummingbird();
  /// design_gains(QuadrotorParams::crazyflie(), Se3GainDesign::crazyflie()).
  static Se3ControllerParams crazyflie();
};

/// Closed-loop targets from which design_gains() derives the gains.
///
/// Position: with R = R_d and small errors, m e_q'' = -k_q e_q - k_v e_v, so
///   k_q = m omega_q^2,  k_v = 2 zeta_q omega_q m.
/// Attitude: for R = R_d exp(hat(theta a)), the paper's error is exactly
///   e_R = sin(theta/2) a  (|theta| < pi), i.e. theta/2 when small. With the
///   rotor lag (M reaches the body through 1/(tau_m s + 1)) one axis obeys
///   (tau_m s + 1) J s^2 theta = -(k_Omega s + k_R/2) theta, and the gains put
///   its three poles at the pair (omega_R, zeta_R) and the real pole
///   p = 1/tau_m - 2 zeta_R omega_R (the poles sum to -1/tau_m whatever the
///   gains): tau_m J (s^2 + 2 zeta_R omega_R s + omega_R^2)(s + p), i.e.
///   k_R = 2 J tau_m omega_R^2 p,  k_Omega = J tau_m (omega_R^2 + 2 zeta_R omega_R p),
///   which tends to k_R = 2 J omega_R^2, k_Omega = 2 zeta_R omega_R J as
///   tau_m -> 0 (used when tau_m = 0). Needs 2 zeta_R omega_R < 1/tau_m.
///   J is the mean of J_xx and J_yy (roll and pitch move the vehicle); yaw,
///   with its larger J_zz, is slower and less damped with the same scalar gains.
/// The position design assumes the attitude loop is much faster (omega_q a
/// fraction of omega_R and p).
struct Se3GainDesign {
  double omega_q = 4.0;   ///< position natural frequency [rad/s]
  double zeta_q = 0.9;    ///< position damping ratio [-]
  double omega_R = 25.0;  ///< attitude natural frequency of the complex pair [rad/s]
  double zeta_R = 0.9;    ///< attitude damping ratio of the complex pair [-]

  /// Hummingbird (tau_m = 5 ms): omega_R = 25, zeta_R = 0.9 (third pole at
  /// p = 200 - 45 = 155 rad/s), omega_q = 4, zeta_q = 0.9.
  static Se3GainDesign hummingbird() { return {4.0, 0.9, 25.0, 0.9}; }
  /// Crazyflie (tau_m = 72 ms: the poles must sum to -13.9 rad/s, which caps
  /// the attitude bandwidth): omega_R = 6, zeta_R = 0.7, real pole
  /// p = 13.89 - 8.4 = 5.49 rad/s; omega_q = 1.2, zeta_q = 1. Chosen from a
  /// sweep: 0.2 % overshoot on a 10 cm step, and with moment-priority
  /// allocation a 170 degree recovery (with plain unmix only gains near the
  /// stability limit recovered in the sweep: see Allocation); omega_q >= 1.5 overshoots by several
  /// percent because the attitude loop is too slow for it.
  static Se3GainDesign crazyflie() { return {1.2, 1.0, 6.0, 0.7}; }
};

/// Gains for `vehicle` from the closed-loop targets (see Se3GainDesign).
/// Throws perimeter::InputError for invalid vehicle params, non-positive or
/// non-finite targets, or 2 zeta_R omega_R >= 1/tau_m.
Se3ControllerParams design_gains(const QuadrotorParams& vehicle, const Se3GainDesign& design);

/// The flat outputs the controller tracks (eq. (7), (8)), world frame.
struct DesiredState {
  Vec3 q_d{0, 0, 0};        ///< [m]
  Vec3 qdot_d{0, 0, 0};     ///< [m/s]
  Vec3 qddot_d{0, 0, 0};    ///< [m/s^2]
  double psi_d = 0.0;       ///< yaw [rad]; the paper keeps 0
  Vec3 Omega_d{0, 0, 0};    ///< desired body angular velocity [rad/s]; 0 in the paper
};

/// Which guard of Se3Controller::compute() fired (bit mask).
enum Se3Status : std::uint8_t {
  kSe3Ok = 0,
  kSe3ZeroForce = 1,    ///< |F| ~ 0: r3 taken as the current b3 = R e3
  kSe3YawSingular = 2,  ///< r3 parallel to [cos psi, sin psi, 0]: heading from R e1 (or R e2)
  kSe3Inverted = 4,     ///< 1 + tr(R_d^T R) ~ 0: e_R from the rotation axis
};

struct Se3Output {
  double f = 0.0;              ///< collective thrust [N], eq. (9)
  Vec3 M{0, 0, 0};             ///< body moments [N m], eq. (9)
  Mat3 R_d = Mat3::Identity(); ///< desired attitude [r1 r2 r3]
  Vec3 e_R{0, 0, 0};           ///< attitude error [-]
  Vec3 e_Omega{0, 0, 0};       ///< angular-rate error [rad/s]
  Vec3 F{0, 0, 0};             ///< desired force vector [N] (before projection on b3)
  std::uint8_t status = kSe3Ok;  ///< Se3Status bits
};

/// e_R = (R_d^T R - R^T R_d)^vee / (2 sqrt(1 + tr(R_d^T R))) (Sec. 5.1), which
/// equals sin(theta/2) a for R_d^T R = exp(theta hat(a)). At (and within
/// 1 + tr < 1e-10 of) an exact inversion the formula is 0/0; there it returns
/// the unit rotation axis a times sin(theta/2), with a a^T extracted from the
/// symmetric part of R_d^T R (exact near pi), signed to
/// agree with the numerator (or with its largest component positive if the
/// numerator is exactly 0), and sets `inverted`: any axis then turns the
/// vehicle away from the inversion.
Vec3 attitude_error(const Mat3& R, const Mat3& R_d, bool& inverted) noexcept;

/// The on-board geometric controller of Sec. 5.1, eq. (9), after Lee, Leok
/// and McClamroch (2010), without their Omega_d-derivative terms:
///   F = -k_q e_q - k_v e_v + m g e3 + m qddot_d,   f = F . R e3,
///   r3 = F/|F|, r2 = r3 x [cos psi_d, sin psi_d, 0] / |...|, r1 = r2 x r3,
///   e_Omega = Omega - R^T R_d Omega_d,
///   M = -k_R e_R - k_Omega e_Omega + Omega x J Omega.
/// m, g and J are the controller's model of the vehicle (they may differ from
/// the simulated vehicle). compute() never throws and never returns NaN for
/// finite inputs; see Se3Status for the singular cases.
class Se3Controller {
 public:
  /// Throws perimeter::InputError if either params fail validate().
  Se3Controller(const QuadrotorParams& vehicle, const Se3ControllerParams& gains);

  void compute(const QuadrotorState& state, const DesiredState& desired, Se3Output& out) const noexcept;

  /// Rotor commands for (out.f, out.M). Default: unmix(), not saturated
  /// (step() clamps to [0, f_max]); see Allocation for moment priority.
  Vec4 rotor_commands(const Se3Output& out, Allocation mode = Allocation::unmix) const noexcept {
    return allocate(vehicle_, out.f, out.M, mode);
  }

  const QuadrotorParams& vehicle() const noexcept { return vehicle_; }
  const Se3ControllerParams& gains() const noexcept { return gains_; }

 private:
  QuadrotorParams vehicle_;
  Se3ControllerParams gains_;
};

/// Rotor commands for (f, M) on `vehicle`: unmix() by default, not saturated
/// (see Allocation).
inline Vec4 rotor_commands(const QuadrotorParams& vehicle, double f, const Vec3& M,
                           Allocation mode = Allocation::unmix) noexcept {
  return allocate(vehicle, f, M, mode);
}

}  // namespace perimeter::dynamics
