// SPDX-License-Identifier: MIT
#pragma once
// Invariant checks of the paper's lemmas, for users' own curves and tests
// (as Ceres ships manifold_test_utils.h).

#include "perimeter/core/types.hpp"
#include "perimeter/curve/curve.hpp"

namespace perimeter::testing {

/// dV/dt = grad V . u for V = alpha1^2 + alpha2^2 (Lemma 1). Lemma 1 and
/// Lemma 4 state that it is <= 0 for the field of eq. (4) without neighbours
/// (and for any phi, lambda in [0, 1]), and < 0 off Gamma where grad alpha1 != 0.
inline double lyapunov_rate(const curve::Curve& c, const Vec3& q, const Vec3& u) {
  const curve::CurveSample s = c.evaluate(q);
  const Vec3 grad_V = 2.0 * s.alpha1 * s.grad_alpha1 + 2.0 * s.alpha2 * s.grad_alpha2;
  return grad_V.dot(u);
}

/// |t . grad alpha1| + |t . grad alpha2|, relative: the tangential term of
/// eq. (4) is orthogonal to both gradients.
inline double tangent_orthogonality_error(const curve::Curve& c, const Vec3& q) {
  const curve::CurveSample s = c.evaluate(q);
  const double scale = s.tangent.norm() * (s.grad_alpha1.norm() + s.grad_alpha2.norm()) + 1e-300;
  return (std::abs(s.tangent.dot(s.grad_alpha1)) + std::abs(s.tangent.dot(s.grad_alpha2))) / scale;
}

}  // namespace perimeter::testing
