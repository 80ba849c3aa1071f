// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <string>

namespace perimeter::curve {

/// Value and gradient of a scalar function of (x, y).
struct PlanarGrad {
  double value = 0.0;
  double dx = 0.0;  ///< d/dx
  double dy = 0.0;  ///< d/dy
};

/// Value, gradient and Hessian of a scalar function of (x, y).
struct PlanarHessian {
  double value = 0.0;
  double dx = 0.0;
  double dy = 0.0;
  double dxx = 0.0;
  double dxy = 0.0;
  double dyy = 0.0;
};

/// A smooth scalar function of the horizontal coordinates (x, y) with exact
/// derivatives: alpha1 (Sec. 2: independent of z) and Phi of eq. (2).
///
/// Implementations are immutable after construction; evaluation is const,
/// noexcept, thread-safe and never allocates.
class PlanarFunction {
 public:
  virtual ~PlanarFunction() = default;

  /// Value and exact gradient at (x, y).
  virtual PlanarGrad eval_grad(double x, double y) const noexcept = 0;

  /// Most points one eval_grad_batch() call takes.
  static constexpr std::size_t kBatch = 256;

  /// eval_grad at the n <= kBatch points (x[k], y[k]) into value[k], dx[k]
  /// and dy[k]: the same bits as n calls of eval_grad (the default makes
  /// them); implementations override it to evaluate many points per virtual
  /// call, in loops the compiler vectorises (the engine's pass 1).
  virtual void eval_grad_batch(std::size_t n, const double* x, const double* y, double* value, double* dx,
                               double* dy) const noexcept {
    for (std::size_t k = 0; k < n; ++k) {
      const PlanarGrad g = eval_grad(x[k], y[k]);
      value[k] = g.value;
      dx[k] = g.dx;
      dy[k] = g.dy;
    }
  }

  /// Value, exact gradient and exact Hessian at (x, y).
  virtual PlanarHessian eval_hessian(double x, double y) const noexcept = 0;

  /// A textual form that the expression grammar (DESIGN.md) parses back to
  /// the same function.
  virtual std::string to_expression() const = 0;
};

}  // namespace perimeter::curve
