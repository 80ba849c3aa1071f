// SPDX-License-Identifier: MIT
#include "perimeter/dynamics/se3_controller.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include <Eigen/Geometry>

#include "perimeter/core/require.hpp"

namespace perimeter::dynamics {
namespace {

void require_gain(const char* type, const char* field, double v) {
  require(std::isfinite(v) && v > 0.0, type, ".", field, " must be finite and > 0 (got ", v, ")");
}

/// Below this |r3 x b| (sine of the angle between thrust axis and heading
/// vector) the heading vector no longer defines a yaw.
constexpr double kYawSingular = 1e-6;
/// Below this 1 + tr(R_d^T R) (= 4 cos^2(theta/2)) the e_R formula is
/// replaced by the axis extraction (theta within 1e-5 rad of pi).
constexpr double kInversion = 1e-10;
/// Below |F| / m = 1e-9 m/s^2 the force has no direction worth following.
constexpr double kForceFloorAccel = 1e-9;

void set_bit(std::uint8_t& status, Se3Status bit) noexcept {
  status = static_cast<std::uint8_t>(status | bit);
}

}  // namespace

void Se3ControllerParams::validate() const {
  require_gain("Se3ControllerParams", "k_q", k_q);
  require_gain("Se3ControllerParams", "k_v", k_v);
  require_gain("Se3ControllerParams", "k_R", k_R);
  require_gain("Se3ControllerParams", "k_Omega", k_Omega);
}

Se3ControllerParams Se3ControllerParams::hummingbird() {
  return design_gains(QuadrotorParams::hummingbird(), Se3GainDesign::hummingbird());
}

Se3ControllerParams Se3ControllerParams::crazyflie() {
  return design_gains(QuadrotorParams::crazyflie(), Se3GainDesign::crazyflie());
}

Se3ControllerParams design_gains(const QuadrotorParams& vehicle, const Se3GainDesign& design) {
  vehicle.validate();
  require_gain("Se3GainDesign", "omega_q", design.omega_q);
  require_gain("Se3GainDesign", "zeta_q", design.zeta_q);
  require_gain("Se3GainDesign", "omega_R", design.omega_R);
  require_gain("Se3GainDesign", "zeta_R", design.zeta_R);
  const double m = vehicle.mass;
  const double j = 0.5 * (vehicle.J(0, 0) + vehicle.J(1, 1));  // roll/pitch inertia
  const double w = design.omega_R;
  const double z = design.zeta_R;
  Se3ControllerParams k;
  k.k_q = m * design.omega_q * design.omega_q;
  k.k_v = 2.0 * design.zeta_q * design.omega_q * m;
  if (vehicle.tau_m > 0.0) {
    // (tau s + 1)(J s^2) + k_Omega s + k_R/2 = tau J (s^2 + 2 z w s + w^2)(s + p)
    // with p = 1/tau - 2 z w.
    const double tau = vehicle.tau_m;
    const double p = 1.0 / tau - 2.0 * z * w;
    require(p > 0.0, "Se3GainDesign.omega_R must satisfy 2 zeta_R omega_R < 1/tau_m = ", 1.0 / tau,
            " (got omega_R = ", w, ", zeta_R = ", z, ")");
    k.k_R = 2.0 * j * tau * w * w * p;
    k.k_Omega = j * tau * (w * w + 2.0 * z * w * p);
  } else {
    k.k_R = 2.0 * j * w * w;  // e_R ~ theta/2
    k.k_Omega = 2.0 * z * w * j;
  }
  return k;
}

Vec3 attitude_error(const Mat3& R, const Mat3& R_d, bool& inverted) noexcept {
  const Mat3 E = R_d.transpose() * R;
  const Vec3 n = vee(E - E.transpose());  // 2 sin(theta) a
  const double s = 1.0 + E.trace();       // 4 cos^2(theta/2)
  if (s > kInversion) {
    inverted = false;
    return n / (2.0 * std::sqrt(s));  // Sec. 5.1
  }
  // theta ~ pi. For E = exp(theta hat(a)), the symmetric part is
  // (E + E^T)/2 = cos(theta) I + (1 - cos(theta)) a a^T, so
  // S = (E + E^T)/2 - cos(theta) I = (1 - cos(theta)) a a^T exactly; its
  // column with the largest diagonal is (1 - cos) a_k a with a_k^2 >= 1/3.
  inverted = true;
  const double cos_theta = 0.5 * (E.trace() - 1.0);
  const Mat3 S = 0.5 * (E + E.transpose()) - cos_theta * Mat3::Identity();
  Eigen::Index k = 0;
  S.diagonal().maxCoeff(&k);
  Vec3 a = S.col(k);
  const double na = a.norm();
  if (!(na > 0.0)) {
    a = Vec3::Unit(k);  // unreachable for a rotation (S has trace 2 - 2 cos ~ 4)
  } else {
    a /= na;
  }
  if (n.dot(a) < 0.0) a = -a;
  return a * std::sqrt(std::max(0.0, 1.0 - 0.25 * s));  // sin(theta/2) a
}

Se3Controller::Se3Controller(const QuadrotorParams& vehicle, const Se3ControllerParams& gains)
    : vehicle_(vehicle), gains_(gains) {
  vehicle_.validate();
  gains_.validate();
}

void Se3Controller::compute(const QuadrotorState& state, const DesiredState& desired,
                            Se3Output& out) const noexcept {
  const double m = vehicle_.mass;
  const Mat3& R = state.R;
  std::uint8_t status = kSe3Ok;

  // eq. (9), translational part.
  const Vec3 e_q = state.position - desired.q_d;
  const Vec3 e_v = state.velocity - desired.qdot_d;
  Vec3 F = -gains_.k_q * e_q - gains_.k_v * e_v + m * desired.qddot_d;
  F.z() += m * vehicle_.g;
  out.F = F;
  out.f = F.dot(R.col(2));  // f = F . R e3

  // Desired attitude R_d = [r1 r2 r3].
  const double nF = F.norm();
  Vec3 r3;
  if (nF > kForceFloorAccel * m) {
    r3 = F / nF;
  } else {
    r3 = R.col(2);  // no force direction: keep the current thrust axis
    set_bit(status, kSe3ZeroForce);
  }
  const Vec3 heading(std::cos(desired.psi_d), std::sin(desired.psi_d), 0.0);
  Vec3 r1;
  Vec3 r2;
  Vec3 c = r3.cross(heading);
  double nc = c.norm();
  if (nc > kYawSingular) {
    r2 = c / nc;
    r1 = r2.cross(r3);
  } else {
    set_bit(status, kSe3YawSingular);
    c = r3.cross(R.col(0));  // keep the current heading b1
    nc = c.norm();
    if (nc > kYawSingular) {
      r2 = c / nc;
      r1 = r2.cross(r3);
    } else {
      // b1 is parallel to r3, so b2 is perpendicular to it (|r3 x b2| = 1
      // to rounding): keep b2 as r2's direction.
      c = R.col(1).cross(r3);
      r1 = c / c.norm();
      r2 = r3.cross(r1);
    }
  }
  out.R_d.col(0) = r1;
  out.R_d.col(1) = r2;
  out.R_d.col(2) = r3;

  bool inverted = false;
  out.e_R = attitude_error(R, out.R_d, inverted);
  if (inverted) set_bit(status, kSe3Inverted);
  out.e_Omega = state.Omega - R.transpose() * (out.R_d * desired.Omega_d);

  // eq. (9), rotational part.
  out.M = -gains_.k_R * out.e_R - gains_.k_Omega * out.e_Omega +
          state.Omega.cross(vehicle_.J * state.Omega);
  out.status = status;
}

}  // namespace perimeter::dynamics
