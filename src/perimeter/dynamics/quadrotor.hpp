// SPDX-License-Identifier: MIT
#pragma once

#include <cstdint>

#include <Eigen/Core>

#include "perimeter/core/types.hpp"

namespace perimeter::dynamics {

using Vec4 = Eigen::Vector4d;  ///< one value per rotor, rotors 1..4 at indices 0..3
using Mat3 = Eigen::Matrix3d;
using Mat4 = Eigen::Matrix4d;

/// Where the four rotors sit and which way they spin. Frames: world z up
/// (docs/conventions.md), body b1 forward, b2 left, b3 up along the thrust.
/// A rotor at body position r = (x, y, 0) with thrust f b3 gives the moment
/// r x (f b3) = (y f, -x f, 0): M1 = sum y_i f_i, M2 = -sum x_i f_i.
/// A rotor spinning counter-clockwise seen from above (spin +b3) drags the
/// body the other way: its reaction yaw moment is -c f_i; clockwise: +c f_i.
///
/// plus (the paper's Sec. 5.1 matrix, read with z up):
///   rotor 1 at (0, +d)  CCW      rotor 2 at (-d, 0)  CW
///   rotor 3 at (0, -d)  CCW      rotor 4 at (+d, 0)  CW
///   i.e. rotors 4, 1, 2, 3 at 0, 90, 180, 270 degrees (numbered
///   counter-clockwise), and
///     [f M1 M2 M3]^T = [ 1  1  1  1 ;
///                        d  0 -d  0 ;
///                        0  d  0 -d ;
///                       -c  c -c  c ] [f1 f2 f3 f4]^T.
///
/// x: the plus frame turned by -45 degrees about b3, numbering and spin
/// directions kept, so with s = d / sqrt(2) (d is still centre-to-rotor):
///   rotor 1 at (+s, +s) front-left  CCW   rotor 2 at (-s, +s) rear-left  CW
///   rotor 3 at (-s, -s) rear-right  CCW   rotor 4 at (+s, -s) front-right CW
///   M1 = sum y_i f_i  = s ( f1 + f2 - f3 - f4)
///   M2 = -sum x_i f_i = s (-f1 + f2 + f3 - f4)
///   M3 = c (-f1 + f2 - f3 + f4)   (spins unchanged)
///     [f M1 M2 M3]^T = [ 1  1  1  1 ;
///                        s  s -s -s ;
///                       -s  s  s -s ;
///                       -c  c -c  c ] [f1 f2 f3 f4]^T.
/// In both layouts the rows of the matrix are mutually orthogonal, so the
/// inverse is A^T diag(1 / |row_k|^2) (see unmix()).
///
/// custom: the rotors where QuadrotorParams::rotors puts them (any body
/// positions, any yaw directions), e.g. RotorPy's: with rotor i at
/// (x_i, y_i, z_i) and yaw direction s_i (+1: reaction yaw moment +c f_i,
/// a rotor spinning clockwise seen from above; -1: counter-clockwise)
///     [f M1 M2 M3]^T = [ 1 ... 1 ; y_1 ... y_4 ; -x_1 ... -x_4 ;
///                        c s_1 ... c s_4 ] [f1 f2 f3 f4]^T
/// (z_i moves no moment: every thrust is along b3). Its rows need not be
/// orthogonal: unmix() then solves with the full inverse.
enum class RotorLayout : std::uint8_t { plus, x, custom };

/// Where each rotor sits and which way its reaction yaw moment turns the
/// body, for RotorLayout::custom (rotor_geometry() gives the same for plus
/// and x). `directions` has RotorPy's meaning (its quad_params
/// 'rotor_directions'): the yaw moment of rotor i is directions(i) c f_i.
struct RotorGeometry {
  Eigen::Matrix<double, 4, 3> positions = Eigen::Matrix<double, 4, 3>::Zero();  ///< rotor i's hub, body frame [m]
  Vec4 directions{-1.0, 1.0, -1.0, 1.0};  ///< +1 or -1: yaw moment per newton +c or -c
};

/// What the first-order rotor lag of time constant tau_m acts on.
enum class MotorLag : std::uint8_t {
  /// The thrust: tau_m fdot_i = f_cmd,i - f_i (default).
  thrust,
  /// The rotor speed w_i, with f_i = k w_i^2 (RotorPy's model:
  /// tau_m wdot_i = w_cmd,i - w_i): then sqrt(f_i) obeys the same linear
  /// lag, tau_m d sqrt(f_i)/dt = sqrt(f_cmd,i) - sqrt(f_i), whatever k is,
  /// so no thrust coefficient is needed.
  rotor_speed,
};

/// Physical parameters of one quadrotor (Sec. 5.1). Immutable tuning; call
/// validate() at the API boundary, the hot functions assume valid params.
struct QuadrotorParams {
  double mass = 0.5;  ///< m [kg]
  Mat3 J = Eigen::Vector3d(3.65e-3, 3.68e-3, 7.03e-3).asDiagonal();  ///< inertia, body frame [kg m^2]
  double d = 0.17;             ///< centre of mass to rotor axis [m]
  double c = 1.36e-7 / 5.57e-6;  ///< yaw moment per unit thrust, k_m / k_f [m]
  double tau_m = 0.005;        ///< rotor thrust time constant [s]; 0: instant
  double f_max = 5.57e-6 * 1500.0 * 1500.0;  ///< maximum thrust of one rotor [N]
  double g = 9.81;             ///< gravitational acceleration [m/s^2]
  double linear_drag = 0.0;    ///< world-frame translational drag: F = -linear_drag v [N s/m]
  RotorLayout layout = RotorLayout::plus;
  MotorLag lag = MotorLag::thrust;  ///< what tau_m lags (see MotorLag)
  /// The rotors of RotorLayout::custom (ignored by plus and x).
  RotorGeometry rotors{};
  /// Thrust coefficient k_eta of f_i = k_eta omega_i^2 [N/(rad/s)^2]: only
  /// for rotor speeds in and out (rotor_speeds(), thrusts_from_rotor_speeds());
  /// the model itself works in thrust (c = k_m / k_eta, f_max = k_eta omega_max^2).
  double k_eta = 5.57e-6;

  /// Throws perimeter::InputError naming the offending field and its value
  /// (mass, d, c, f_max > 0; tau_m, g, linear_drag >= 0; all finite; J
  /// symmetric positive definite; k_eta > 0; for RotorLayout::custom the
  /// rotor positions finite, the directions +1 or -1, and the rotors able
  /// to hold level hover: the mixer matrix invertible and unmix(m g, 0)
  /// positive on every rotor). The rigid-body triangle inequality
  /// J_i + J_j >= J_k is not enforced (the Crazyflie preset breaks it).
  void validate() const;

  /// Thrust of one rotor that holds hover, m g / 4 [N].
  double hover_thrust() const noexcept { return mass * g / 4.0; }

  /// AscTec Hummingbird as parameterised by RotorPy
  /// (spencerfolk/rotorpy, rotorpy/vehicles/hummingbird_params.py):
  /// m = 0.5 kg, J = diag(3.65e-3, 3.68e-3, 7.03e-3) kg m^2, arm 0.17 m,
  /// k_eta = 5.57e-6 N/(rad/s)^2, k_m = 1.36e-7 N m/(rad/s)^2 so
  /// c = k_m / k_eta = 0.02442 m, tau_m = 0.005 s, rotor speed <= 1500 rad/s so
  /// f_max = k_eta 1500^2 = 12.53 N (thrust/weight about 10). RotorPy lags the
  /// rotor speed; here the lag acts on thrust (see step()). Plus layout, as
  /// the paper's matrix (the Hummingbird flies "+").
  static QuadrotorParams hummingbird();

  /// Bitcraze Crazyflie 2.x as parameterised by RotorPy
  /// (rotorpy/vehicles/crazyflie_params.py, after Forster 2015, "System
  /// Identification of the Crazyflie 2.0 Nano Quadrocopter"):
  /// m = 0.03 kg, J = diag(1.43e-5, 1.43e-5, 2.89e-5) kg m^2, arm 0.043 m,
  /// k_eta = 2.3e-8 N/(rad/s)^2, k_m = 7.8e-10 N m/(rad/s)^2 so
  /// c = 7.8e-10 / 2.3e-8 = 0.03391 m, tau_m = 0.072 s, rotor speed <= 2500 rad/s
  /// so f_max = 2.3e-8 2500^2 = 0.14375 N (thrust/weight 1.95). Note
  /// Jxx + Jyy = 2.86e-5 < Jzz = 2.89e-5: no rigid body has this inertia
  /// (kept as published; the dynamics do not care). RotorPy
  /// places the rotors in "x"; this preset keeps the paper's plus layout so
  /// that every preset uses the Sec. 5.1 matrix; set layout = x for the
  /// real airframe.
  static QuadrotorParams crazyflie();

  /// RotorPy's Crazyflie as RotorPy flies it (rotorpy/vehicles/
  /// crazyflie_params.py with multirotor.py, aero off): crazyflie()'s
  /// physical values with RotorPy's own rotors, RotorLayout::custom with
  /// r1 = d (+1, +1, 0)/sqrt2, r2 = d (+1, -1, 0)/sqrt2, r3 = d (-1, -1, 0)/sqrt2,
  /// r4 = d (-1, +1, 0)/sqrt2 and rotor_directions (+1, -1, +1, -1), and the
  /// lag on rotor speed (MotorLag::rotor_speed, tau_m = 0.072 s). Rotor i
  /// here is RotorPy's rotor i; rotor speeds omega_i = sqrt(f_i / k_eta).
  /// Left out, as everywhere in this model: RotorPy's parasitic and rotor
  /// drag, induced inflow (k_d, k_z; its aero=True default) and motor noise.
  static QuadrotorParams crazyflie_rotorpy();

  /// The same for RotorPy's Hummingbird (hummingbird_params.py): RotorPy's
  /// x-frame rotors and directions, rotor-speed lag (tau_m = 0.005 s).
  static QuadrotorParams hummingbird_rotorpy();
};

/// The rotor positions and yaw directions of params.layout (plus, x: the
/// tables above; custom: params.rotors).
RotorGeometry rotor_geometry(const QuadrotorParams& params) noexcept;

/// Rotor speeds [rad/s] of rotor thrusts [N]: omega = sqrt(f / k_eta)
/// (negative thrusts count as 0).
Vec4 rotor_speeds(const QuadrotorParams& params, const Vec4& thrusts) noexcept;
/// Rotor thrusts [N] of rotor speeds [rad/s]: f = k_eta omega^2 (negative
/// speeds count as 0: the rotors do not reverse).
Vec4 thrusts_from_rotor_speeds(const QuadrotorParams& params, const Vec4& speeds) noexcept;

/// What evolves. World frame for position and velocity, body frame for Omega.
struct QuadrotorState {
  Vec3 position{0, 0, 0};     ///< q [m]
  Vec3 velocity{0, 0, 0};     ///< qdot [m/s]
  Mat3 R = Mat3::Identity();  ///< body to world rotation, columns b1 b2 b3
  Vec3 Omega{0, 0, 0};        ///< body angular velocity [rad/s]
  Vec4 rotor_thrusts{0, 0, 0, 0};  ///< actual thrust of rotors 1..4 [N]
};

/// At rest at `position`, level, rotors already at the hover thrust.
QuadrotorState hover_state(const QuadrotorParams& params, const Vec3& position) noexcept;

/// Collective thrust and body moments.
struct Wrench {
  double f = 0.0;      ///< collective thrust along b3 [N]
  Vec3 M{0, 0, 0};     ///< body moments M1 M2 M3 [N m]
};

/// hat(x) y = x cross y.
Mat3 hat(const Vec3& x) noexcept;
/// Inverse of hat: (A(2,1), A(0,2), A(1,0)). Precondition: A skew-symmetric
/// (for other A it returns the vee of no particular part; callers pass
/// differences B - B^T).
Vec3 vee(const Mat3& A) noexcept;

/// The 4x4 matrix of Sec. 5.1 for params.layout (see RotorLayout).
Mat4 mixer_matrix(const QuadrotorParams& params) noexcept;
/// [f M]^T = mixer_matrix [f1..f4]^T (Sec. 5.1).
Wrench mix(const QuadrotorParams& params, const Vec4& rotor_thrusts) noexcept;
/// Exact inverse of mix: the rotor thrusts that produce (f, M). No
/// saturation: the result may be negative or above f_max (step() clamps).
Vec4 unmix(const QuadrotorParams& params, double f, const Vec3& M) noexcept;

/// How a wrench (f, M) becomes rotor commands.
enum class Allocation : std::uint8_t {
  /// unmix(): the exact inverse. Commands outside [0, f_max] are left to
  /// step(), which clamps each rotor on its own, so a saturated rotor
  /// changes f and M together (an inverted vehicle asked for f < 0 can get
  /// all four rotors clamped to 0 and no moment at all).
  unmix,
  /// Moment priority ("air mode", as in PX4 and Betaflight): keep M and give
  /// up collective thrust. The moment part u_M = unmix(0, M) sums to zero
  /// over the rotors and every moment row of the matrix sums to zero, so a
  /// common offset b changes f only: commands u_M + b with b = f/4 clamped to
  /// [-min u_M, f_max - max u_M]. If the spread max u_M - min u_M exceeds
  /// f_max, u_M is first scaled down to spread f_max (M keeps its direction).
  /// The result always lies in [0, f_max].
  moment_priority,
};

/// Rotor commands [N] for the wrench (f, M) on `params` (see Allocation).
Vec4 allocate(const QuadrotorParams& params, double f, const Vec3& M, Allocation mode) noexcept;

/// Which rotor commands step() clamped: bit i for rotor i + 1.
struct StepStatus {
  std::uint8_t clamped_low = 0;   ///< command < 0 or NaN, used as 0
  std::uint8_t clamped_high = 0;  ///< command > f_max, used as f_max
  bool saturated() const noexcept { return (clamped_low | clamped_high) != 0; }
};

/// Advances `state` by dt [s] under the rotor thrust commands [N]:
///  1. each command is clamped to [0, f_max] (NaN counts as 0);
///  2. with the command held over the step, each rotor follows its lag
///     exactly: for MotorLag::thrust
///       f(s) = f_cmd + (f(0) - f_cmd) exp(-s/tau_m),  s in [0, dt],
///     for MotorLag::rotor_speed the same law on sqrt(f); tau_m = 0 gives
///     f(s) = f_cmd at once. state.rotor_thrusts becomes f(dt);
///  3. the wrench (f, M) = mix(f) enters the rigid body at the RK4 stages:
///     f(0) at the first, f(dt) at the last, and at the two midpoint stages
///     the thrust f_mid with dt (f(0) + 4 f_mid + f(dt)) / 6 = int_0^dt f(s) ds
///     exactly (f_mid = f(dt/2) + O(dt^4); Simpson's rule on the exponential
///     would leave ~dt^5/tau_m^4 per step), so the step is a fourth-order
///     discretisation of the continuous-time model, rotor lag included, that
///     integrates the rotor impulse exactly; tau_m = 0: f = f_cmd throughout;
///  4. the rigid body (Sec. 5.1)
///       qdot = v,  m vdot = f R e3 - m g e3 - linear_drag v,
///       Rdot = R hat(Omega),  J Omegadot = M - Omega x J Omega
///     is integrated by one classical RK4 step with R carried as a 3x3
///     matrix through the stages; R is then projected back onto SO(3) by
///     Newton-Schulz polar iterations R <- R (3 I - R^T R) / 2, which
///     converge quadratically to the orthogonal polar factor (the closest
///     rotation in the Frobenius norm; RK4 leaves ||R^T R - I|| ~ (dt
///     |Omega|)^5, one iteration squares it).
/// Conventions (frames, rotor order, signs): docs/conventions.md.
/// Preconditions: valid params, dt > 0 finite, state.R a rotation.
StepStatus step(const QuadrotorParams& params, QuadrotorState& state, const Vec4& rotor_commands,
                double dt) noexcept;

}  // namespace perimeter::dynamics
