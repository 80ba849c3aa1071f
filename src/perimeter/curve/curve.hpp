// SPDX-License-Identifier: MIT
#pragma once

#include <memory>
#include <string>

#include "perimeter/core/types.hpp"
#include "perimeter/curve/planar_function.hpp"

namespace perimeter::curve {

/// Everything the controller needs about the curve at one point q.
struct CurveSample {
  double alpha1 = 0.0;     ///< alpha1(q)
  double alpha2 = 0.0;     ///< alpha2(q) = sigma z - Phi(x, y), eq. (2)
  Vec3 grad_alpha1{0, 0, 0};  ///< (d alpha1/dx, d alpha1/dy, 0)
  Vec3 grad_alpha2{0, 0, 0};  ///< (-dPhi/dx, -dPhi/dy, sigma)
  Vec3 tangent{0, 0, 0};      ///< grad alpha1 x grad alpha2, not normalised
};

/// The closed curve Gamma = {alpha1 = 0} ∩ {alpha2 = 0} of eq. (3), with
/// alpha1 = alpha1(x, y) (a cylinder, Sec. 2) and alpha2 = sigma z - Phi(x, y)
/// (eq. (2), sigma != 0).
///
/// Immutable; evaluate() is const noexcept, thread-safe and allocation-free.
class Curve {
 public:
  /// Throws perimeter::InputError when a function is missing or sigma is 0
  /// or not finite.
  Curve(std::shared_ptr<const PlanarFunction> alpha1, std::shared_ptr<const PlanarFunction> phi,
        double sigma);

  /// alpha1, alpha2, their gradients and the tangent at q.
  CurveSample evaluate(const Vec3& q) const noexcept {
    const PlanarGrad a1 = alpha1_->eval_grad(q.x(), q.y());
    const PlanarGrad ph = phi_->eval_grad(q.x(), q.y());
    CurveSample s;
    s.alpha1 = a1.value;
    s.alpha2 = sigma_ * q.z() - ph.value;  // eq. (2)
    s.grad_alpha1 = Vec3(a1.dx, a1.dy, 0.0);
    s.grad_alpha2 = Vec3(-ph.dx, -ph.dy, sigma_);
    s.tangent = s.grad_alpha1.cross(s.grad_alpha2);  // eq. (4), third term
    return s;
  }

  /// V(q) = alpha1^2 + alpha2^2 (Lemma 1).
  double lyapunov(const Vec3& q) const noexcept {
    const CurveSample s = evaluate(q);
    return s.alpha1 * s.alpha1 + s.alpha2 * s.alpha2;
  }

  const PlanarFunction& alpha1() const noexcept { return *alpha1_; }
  const PlanarFunction& phi() const noexcept { return *phi_; }
  const std::shared_ptr<const PlanarFunction>& alpha1_ptr() const noexcept { return alpha1_; }
  const std::shared_ptr<const PlanarFunction>& phi_ptr() const noexcept { return phi_; }
  double sigma() const noexcept { return sigma_; }

 private:
  std::shared_ptr<const PlanarFunction> alpha1_;
  std::shared_ptr<const PlanarFunction> phi_;
  double sigma_;
};

/// The paper's curve of Sec. 5.3:
///   alpha1 = a x^4 - b x^2 y^2 + c y^4 - 1,
///   alpha2 = z - d (x^2 + y^2) + e   (so sigma = 1, Phi = d (x^2 + y^2) - e).
struct PaperCurveParams {
  double a = 0.3;
  double b = 0.03;
  double c = 0.3;
  double d = -0.5;
  double e = 1.0;
};

/// Builds the paper preset. Throws perimeter::InputError for non-finite
/// parameters.
Curve make_paper_curve(const PaperCurveParams& params = {});

/// The curve scaled about the origin by s > 0: s Gamma, with the field kept
/// at the original's speeds:
///   alpha1_s(x, y) = s alpha1(x / s, y / s),  Phi_s(x, y) = s Phi(x / s, y / s),
/// so alpha2_s(q) = s alpha2(q / s) (eq. (2)): both level-set functions are
/// 1-homogeneous, their gradients at s q are the original ones at q, and so
/// is the tangent t = grad alpha1 x grad alpha2 (eq. (4)): robots circulate
/// s Gamma at the original's speed, and a robot d metres off s Gamma is
/// pulled back as one d metres off a curve of the original's shape and local
/// size would be. (Scaling alpha1's argument alone would shrink t by 1/s and
/// the attraction by 1/s^2: a large curve would barely move.) Exact chain
/// rule. s = 1 returns the curve itself.
/// Throws perimeter::InputError unless s is finite and > 0.
Curve scale_curve(const Curve& curve, double s);

}  // namespace perimeter::curve
