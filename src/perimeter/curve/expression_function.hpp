// SPDX-License-Identifier: MIT
#pragma once

#include <memory>
#include <string>
#include <string_view>

#include "perimeter/curve/expression.hpp"
#include "perimeter/curve/planar_function.hpp"

namespace perimeter::curve {

/// A PlanarFunction given by a user expression (alpha1 or phi of a scenario
/// file). Immutable; evaluation is noexcept, thread-safe and allocation-free.
class ExpressionFunction final : public PlanarFunction {
 public:
  explicit ExpressionFunction(Expression expression) : expression_(std::move(expression)) {}

  PlanarGrad eval_grad(double x, double y) const noexcept override {
    return expression_.eval_grad(x, y);
  }
  void eval_grad_batch(std::size_t n, const double* x, const double* y, double* value, double* dx,
                       double* dy) const noexcept override {
    expression_.eval_grad_batch(n, x, y, value, dx, dy);
  }
  PlanarHessian eval_hessian(double x, double y) const noexcept override {
    return expression_.eval_hessian(x, y);
  }
  /// The source text, which compiles back to the same function.
  std::string to_expression() const override { return expression_.source(); }

  const Expression& expression() const noexcept { return expression_; }

 private:
  Expression expression_;
};

/// Compiles source into a PlanarFunction. Throws ExpressionError.
std::shared_ptr<const PlanarFunction> make_expression_function(std::string_view source);

}  // namespace perimeter::curve
