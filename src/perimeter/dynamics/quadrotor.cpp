// SPDX-License-Identifier: MIT
#include "perimeter/dynamics/quadrotor.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include <Eigen/Dense>

#include "perimeter/core/require.hpp"

namespace perimeter::dynamics {
namespace {

[[noreturn]] void fail(const std::string& field, const std::string& expected, double value) {
  input_error("QuadrotorParams.", field, " must be ", expected, " (got ", value, ")");
}

void require_positive(const char* field, double v) {
  if (!(std::isfinite(v) && v > 0.0)) fail(field, "finite and > 0", v);
}

void require_non_negative(const char* field, double v) {
  if (!(std::isfinite(v) && v >= 0.0)) fail(field, "finite and >= 0", v);
}

/// Time derivative of the rigid-body part of the state (Sec. 5.1).
struct Rates {
  Vec3 qdot;
  Vec3 vdot;
  Mat3 Rdot;
  Vec3 Omegadot;
};

struct RigidBodyModel {
  const QuadrotorParams& p;
  Mat3 J_inv;
  double drag_over_m;

  /// Rates under the wrench (f, M) of this stage, f_over_m = f / m.
  Rates operator()(const Vec3& v, const Mat3& R, const Vec3& Omega, double f_over_m, const Vec3& M) const noexcept {
    Rates r;
    r.qdot = v;
    r.vdot = f_over_m * R.col(2) - drag_over_m * v;  // m qdd = f R e3 - m g e3 - drag v
    r.vdot.z() -= p.g;
    r.Rdot = R * hat(Omega);                             // Rdot = R hat(Omega)
    r.Omegadot = J_inv * (M - Omega.cross(p.J * Omega));  // J Omegadot + Omega x J Omega = M
    return r;
  }
};

/// Rotor thrusts a fraction `a` = 1 - exp(-s/tau_m) of the way from f0 to
/// the command, along the lag of `lag` (exact solution at time s).
Vec4 lagged(MotorLag lag, const Vec4& f0, const Vec4& cmd, double a) noexcept {
  if (lag == MotorLag::thrust) return f0 + a * (cmd - f0);
  Vec4 f;
  for (int i = 0; i < 4; ++i) {
    const double w0 = std::sqrt(f0(i)), w1 = std::sqrt(cmd(i));  // rotor speed up to the factor sqrt(k)
    const double w = w0 + a * (w1 - w0);
    f(i) = w * w;
  }
  return f;
}

/// Newton-Schulz polar iteration, R <- R (3 I - R^T R) / 2, until R^T R = I
/// to a few ulps (at most 4 iterations; RK4 leaves the error tiny, so one
/// usually suffices).
void reorthonormalise(Mat3& R) noexcept {
  for (int it = 0; it < 4; ++it) {
    const Mat3 E = R.transpose() * R - Mat3::Identity();
    if (E.cwiseAbs().maxCoeff() <= 4.0 * Eigen::NumTraits<double>::epsilon()) return;
    R = R * (Mat3::Identity() - 0.5 * E);  // = R (3 I - R^T R) / 2
  }
}

/// Moment priority for any rotor geometry: the commands u_M + t n, with
/// u_M = unmix(0, M) and n = unmix(1, 0) the thrust direction that moves
/// no moment (n > 0 on every rotor: validate()), t as close to f as the box
/// [0, f_max]^4 allows; when no t fits, u_M is first scaled by the largest
/// k in (0, 1] for which one does. For plus and x (n = 1/4) this is the
/// branch in allocate().
Vec4 allocate_moment_priority_general(const QuadrotorParams& params, double f, const Vec3& M) noexcept {
  const Mat4 A_inv = mixer_matrix(params).inverse();
  Vec4 u_M = A_inv * Vec4(0.0, M.x(), M.y(), M.z());
  const Vec4 n = A_inv.col(0);
  // t is feasible when -u_i / n_i <= t <= (f_max - u_i) / n_i for every i;
  // with u scaled by k: k (u_j / n_j - u_i / n_i) <= f_max / n_j for all i, j.
  double k = 1.0;
  for (int i = 0; i < 4; ++i) {
    for (int j = 0; j < 4; ++j) {
      const double gap = u_M(j) / n(j) - u_M(i) / n(i);
      if (gap > 0.0) k = std::min(k, params.f_max / (n(j) * gap));
    }
  }
  u_M *= k;
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 4; ++i) {
    lo = std::max(lo, -u_M(i) / n(i));
    hi = std::min(hi, (params.f_max - u_M(i)) / n(i));
  }
  const double t = std::clamp(f, lo, std::max(lo, hi));
  Vec4 u = u_M + t * n;
  for (int i = 0; i < 4; ++i) u(i) = std::clamp(u(i), 0.0, params.f_max);  // rounding only
  return u;
}

}  // namespace

void QuadrotorParams::validate() const {
  require_positive("mass", mass);
  require_positive("d", d);
  require_positive("c", c);
  require_positive("f_max", f_max);
  require_non_negative("tau_m", tau_m);
  require_non_negative("g", g);
  require_non_negative("linear_drag", linear_drag);
  require_positive("k_eta", k_eta);
  if (layout != RotorLayout::plus && layout != RotorLayout::x && layout != RotorLayout::custom)
    fail("layout", "plus, x or custom", static_cast<double>(static_cast<int>(layout)));
  if (layout == RotorLayout::custom) {
    for (int i = 0; i < 4; ++i) {
      for (int k = 0; k < 3; ++k) {
        if (!std::isfinite(rotors.positions(i, k)))
          fail("rotors.positions(" + std::to_string(i) + "," + std::to_string(k) + ")", "finite", rotors.positions(i, k));
      }
      const double s = rotors.directions(i);
      if (s != 1.0 && s != -1.0) fail("rotors.directions(" + std::to_string(i) + ")", "+1 or -1", s);
    }
    // The rotors must hold level hover with positive thrusts: A invertible
    // (relative to its scale) and A^-1 (m g, 0, 0, 0) > 0 on every rotor.
    const Mat4 A = mixer_matrix(*this);
    const double scale = A.cwiseAbs().maxCoeff();
    const Eigen::FullPivLU<Mat4> lu(A);
    if (lu.rank() < 4 || std::abs(lu.determinant()) <= 1e-12 * std::pow(scale, 4))
      fail("rotors", "positions and directions that give an invertible mixer matrix (|det A|)", lu.determinant());
    const Vec4 hover = lu.solve(Vec4(mass * g, 0.0, 0.0, 0.0));
    if (!(hover.minCoeff() > 0.0))
      fail("rotors", "placed so that level hover needs a positive thrust on every rotor (smallest hover thrust)",
           hover.minCoeff());
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if (!std::isfinite(J(i, j))) fail("J(" + std::to_string(i) + "," + std::to_string(j) + ")", "finite", J(i, j));
  const double scale = J.cwiseAbs().maxCoeff();
  if ((J - J.transpose()).cwiseAbs().maxCoeff() > 1e-12 * scale)
    fail("J", "symmetric (max |J - J^T|)", (J - J.transpose()).cwiseAbs().maxCoeff());
  const Eigen::SelfAdjointEigenSolver<Mat3> eig(J);
  const Vec3 lam = eig.eigenvalues();  // ascending
  if (!(lam(0) > 0.0)) fail("J", "positive definite (smallest eigenvalue)", lam(0));
  // A real rigid body also has J_small + J_mid >= J_large; that is not
  // enforced: RotorPy's Crazyflie (1.43 + 1.43 < 2.89, e-5) breaks it by 1 %.
}

QuadrotorParams QuadrotorParams::hummingbird() {
  QuadrotorParams p;
  p.mass = 0.5;
  p.J = Vec3(3.65e-3, 3.68e-3, 7.03e-3).asDiagonal();
  p.d = 0.17;
  p.c = 1.36e-7 / 5.57e-6;  // k_m / k_eta = 0.024417 m
  p.tau_m = 0.005;
  p.f_max = 5.57e-6 * 1500.0 * 1500.0;  // 12.5325 N
  p.g = 9.81;
  p.layout = RotorLayout::plus;
  p.k_eta = 5.57e-6;
  return p;
}

QuadrotorParams QuadrotorParams::crazyflie() {
  QuadrotorParams p;
  p.mass = 0.03;
  p.J = Vec3(1.43e-5, 1.43e-5, 2.89e-5).asDiagonal();
  p.d = 0.043;
  p.c = 7.8e-10 / 2.3e-8;  // k_m / k_eta = 0.033913 m
  p.tau_m = 0.072;
  p.f_max = 2.3e-8 * 2500.0 * 2500.0;  // 0.14375 N
  p.g = 9.81;
  p.layout = RotorLayout::plus;
  p.k_eta = 2.3e-8;
  return p;
}

QuadrotorParams QuadrotorParams::crazyflie_rotorpy() {
  QuadrotorParams p = crazyflie();
  p.k_eta = 2.3e-8;  // crazyflie_params.py: k_eta = 2.3e-08, k_m = 7.8e-10
  const double s = p.d * 0.70710678118;  // RotorPy's literal 1/sqrt(2)
  p.layout = RotorLayout::custom;
  p.rotors.positions << s, s, 0.0,  // r1
      s, -s, 0.0,                    // r2
      -s, -s, 0.0,                   // r3
      -s, s, 0.0;                    // r4
  p.rotors.directions = Vec4(1.0, -1.0, 1.0, -1.0);
  p.lag = MotorLag::rotor_speed;
  return p;
}

QuadrotorParams QuadrotorParams::hummingbird_rotorpy() {
  QuadrotorParams p = hummingbird();
  const double s = p.d * 0.70710678118;
  p.layout = RotorLayout::custom;
  p.rotors.positions << s, s, 0.0, s, -s, 0.0, -s, -s, 0.0, -s, s, 0.0;
  p.rotors.directions = Vec4(1.0, -1.0, 1.0, -1.0);
  p.lag = MotorLag::rotor_speed;
  return p;
}

RotorGeometry rotor_geometry(const QuadrotorParams& p) noexcept {
  if (p.layout == RotorLayout::custom) return p.rotors;
  RotorGeometry g;  // directions (-1, +1, -1, +1): rotors 1, 3 CCW, 2, 4 CW
  if (p.layout == RotorLayout::x) {
    const double s = p.d / std::sqrt(2.0);
    g.positions << s, s, 0.0, -s, s, 0.0, -s, -s, 0.0, s, -s, 0.0;
  } else {
    g.positions << 0.0, p.d, 0.0, -p.d, 0.0, 0.0, 0.0, -p.d, 0.0, p.d, 0.0, 0.0;
  }
  return g;
}

Vec4 rotor_speeds(const QuadrotorParams& p, const Vec4& thrusts) noexcept {
  return (thrusts.cwiseMax(0.0) / p.k_eta).cwiseSqrt();
}

Vec4 thrusts_from_rotor_speeds(const QuadrotorParams& p, const Vec4& speeds) noexcept {
  const Vec4 w = speeds.cwiseMax(0.0);
  return p.k_eta * w.cwiseProduct(w);
}

QuadrotorState hover_state(const QuadrotorParams& params, const Vec3& position) noexcept {
  QuadrotorState s;
  s.position = position;
  s.rotor_thrusts = Vec4::Constant(params.hover_thrust());
  return s;
}

Mat3 hat(const Vec3& x) noexcept {
  Mat3 A;
  A << 0.0, -x.z(), x.y(),  //
      x.z(), 0.0, -x.x(),   //
      -x.y(), x.x(), 0.0;
  return A;
}

Vec3 vee(const Mat3& A) noexcept { return Vec3(A(2, 1), A(0, 2), A(1, 0)); }

Mat4 mixer_matrix(const QuadrotorParams& p) noexcept {
  Mat4 A;
  const double c = p.c;
  if (p.layout == RotorLayout::custom) {
    // r_i x (f_i b3) = (y_i f_i, -x_i f_i, 0) and the reaction yaw moment
    // directions_i c f_i (RotorLayout::custom).
    for (int i = 0; i < 4; ++i) {
      A(0, i) = 1.0;
      A(1, i) = p.rotors.positions(i, 1);
      A(2, i) = -p.rotors.positions(i, 0);
      A(3, i) = c * p.rotors.directions(i);
    }
  } else if (p.layout == RotorLayout::x) {
    const double s = p.d / std::sqrt(2.0);
    A << 1.0, 1.0, 1.0, 1.0,  //
        s, s, -s, -s,         //
        -s, s, s, -s,         //
        -c, c, -c, c;
  } else {
    const double d = p.d;
    A << 1.0, 1.0, 1.0, 1.0,  // Sec. 5.1
        d, 0.0, -d, 0.0,      //
        0.0, d, 0.0, -d,      //
        -c, c, -c, c;
  }
  return A;
}

Wrench mix(const QuadrotorParams& params, const Vec4& rotor_thrusts) noexcept {
  const Vec4 w = mixer_matrix(params) * rotor_thrusts;
  return Wrench{w(0), Vec3(w(1), w(2), w(3))};
}

Vec4 unmix(const QuadrotorParams& params, double f, const Vec3& M) noexcept {
  if (params.layout == RotorLayout::custom) {  // rows not orthogonal in general
    return mixer_matrix(params).inverse() * Vec4(f, M.x(), M.y(), M.z());
  }
  // The rows a_k of A are mutually orthogonal (RotorLayout), so
  // A^-1 = A^T diag(1 / |a_k|^2): exact, no factorisation.
  const Mat4 A = mixer_matrix(params);
  const Vec4 w(f, M.x(), M.y(), M.z());
  const Vec4 scaled = w.cwiseQuotient(A.rowwise().squaredNorm());
  return A.transpose() * scaled;
}

Vec4 allocate(const QuadrotorParams& params, double f, const Vec3& M, Allocation mode) noexcept {
  if (mode == Allocation::unmix) return unmix(params, f, M);
  if (params.layout == RotorLayout::custom) return allocate_moment_priority_general(params, f, M);
  Vec4 u_M = unmix(params, 0.0, M);
  const double spread = u_M.maxCoeff() - u_M.minCoeff();
  if (spread > params.f_max) u_M *= params.f_max / spread;
  const double lo = -u_M.minCoeff();
  const double hi = params.f_max - u_M.maxCoeff();
  const double b = std::clamp(0.25 * f, lo, std::max(lo, hi));  // hi >= lo up to rounding
  Vec4 u = u_M + Vec4::Constant(b);
  for (int i = 0; i < 4; ++i) u(i) = std::clamp(u(i), 0.0, params.f_max);  // rounding only
  return u;
}

StepStatus step(const QuadrotorParams& p, QuadrotorState& s, const Vec4& rotor_commands, double dt) noexcept {
  StepStatus status;
  Vec4 cmd;
  for (int i = 0; i < 4; ++i) {
    const double u = rotor_commands(i);
    const auto bit = static_cast<std::uint8_t>(1u << i);
    if (!(u >= 0.0)) {  // negative or NaN
      cmd(i) = 0.0;
      status.clamped_low = static_cast<std::uint8_t>(status.clamped_low | bit);
    } else if (u > p.f_max) {
      cmd(i) = p.f_max;
      status.clamped_high = static_cast<std::uint8_t>(status.clamped_high | bit);
    } else {
      cmd(i) = u;
    }
  }

  // Rotor lag, exact for a command held over the step (tau fdot = f_cmd - f,
  // or the same on sqrt(f)): f(0), the midpoint thrust, f(dt) for the stages.
  const Vec4 f_start = s.rotor_thrusts.cwiseMax(0.0);  // a state below 0 would have no rotor speed
  Wrench w0, w_half, w_end;
  const double a_end = p.tau_m > 0.0 ? -std::expm1(-dt / p.tau_m) : 1.0;  // 1 - exp(-dt / tau_m)
  if (a_end < 1.0) {
    s.rotor_thrusts = lagged(p.lag, f_start, cmd, a_end);
    // The midpoint stages get the thrust that makes RK4's quadrature of the
    // thrust, dt (f(0) + 4 f_mid + f(dt)) / 6, equal to its exact integral
    // over the step (the lag is exponential, so Simpson's rule on f(dt/2)
    // would leave an error ~ dt^5 / tau_m^4 per step, 1e-7 rad/s in Omega
    // at tau_m = 5 ms). It differs from f(dt/2) by O(dt^4): still 4th order.
    const double r = p.tau_m / dt;
    Vec4 mean;  // (1/dt) int_0^dt f
    if (p.lag == MotorLag::thrust) {
      mean = cmd + (r * a_end) * (f_start - cmd);
    } else {
      const double a2 = -std::expm1(-2.0 * dt / p.tau_m);  // 1 - exp(-2 dt / tau_m)
      for (int i = 0; i < 4; ++i) {
        const double w1 = std::sqrt(cmd(i)), b = std::sqrt(f_start(i)) - w1;  // sqrt f = w1 + b e(s)
        mean(i) = w1 * w1 + 2.0 * w1 * b * r * a_end + b * b * 0.5 * r * a2;
      }
    }
    w0 = mix(p, f_start);
    w_half = mix(p, 0.25 * (6.0 * mean - f_start - s.rotor_thrusts));
    w_end = mix(p, s.rotor_thrusts);
  } else {
    s.rotor_thrusts = cmd;
    w0 = w_half = w_end = mix(p, cmd);
  }
  const RigidBodyModel model{p, p.J.inverse(), p.linear_drag / p.mass};

  // Classical RK4 on (q, v, R, Omega), R as a 3x3 matrix; the wrench at
  // each stage (f(0); f_mid twice; f(dt)).
  const double h2 = 0.5 * dt;
  const Rates k1 = model(s.velocity, s.R, s.Omega, w0.f / p.mass, w0.M);
  const Rates k2 = model(s.velocity + h2 * k1.vdot, s.R + h2 * k1.Rdot, s.Omega + h2 * k1.Omegadot,
                         w_half.f / p.mass, w_half.M);
  const Rates k3 = model(s.velocity + h2 * k2.vdot, s.R + h2 * k2.Rdot, s.Omega + h2 * k2.Omegadot,
                         w_half.f / p.mass, w_half.M);
  const Rates k4 = model(s.velocity + dt * k3.vdot, s.R + dt * k3.Rdot, s.Omega + dt * k3.Omegadot,
                         w_end.f / p.mass, w_end.M);
  const double h6 = dt / 6.0;
  s.position += h6 * (k1.qdot + 2.0 * k2.qdot + 2.0 * k3.qdot + k4.qdot);
  s.velocity += h6 * (k1.vdot + 2.0 * k2.vdot + 2.0 * k3.vdot + k4.vdot);
  s.R += h6 * (k1.Rdot + 2.0 * k2.Rdot + 2.0 * k3.Rdot + k4.Rdot);
  s.Omega += h6 * (k1.Omegadot + 2.0 * k2.Omegadot + 2.0 * k3.Omegadot + k4.Omegadot);
  reorthonormalise(s.R);
  return status;
}

}  // namespace perimeter::dynamics
