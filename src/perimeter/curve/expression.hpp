// SPDX-License-Identifier: MIT
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "perimeter/core/error.hpp"
#include "perimeter/curve/planar_function.hpp"

namespace perimeter::curve {

/// A syntax or size error in an expression. what() is "column C: reason";
/// the caller prefixes the field name (e.g. "curve.alpha1: ").
class ExpressionError : public perimeter::InputError {
 public:
  ExpressionError(std::size_t column, std::string reason);

  /// 1-based column into the source string.
  std::size_t column() const noexcept { return column_; }
  /// The problem, without the column.
  const std::string& reason() const noexcept { return reason_; }

 private:
  std::size_t column_;
  std::string reason_;
};

/// A user-written scalar function of (x, y), compiled once to a flat tape.
///
/// Grammar (DESIGN.md, "Expressions"): decimal numbers, the variables x y,
/// the constant pi, binary + - * / ^ (^ right-associative and tighter than
/// unary minus: -x^2 = -(x^2)), unary - and +, parentheses, and the
/// functions sin cos tan exp log sqrt tanh (one argument), atan2(y, x) and
/// pow(a, b) (two arguments).
///
/// Evaluation is const, noexcept, thread-safe and allocation-free: the tape
/// runs on a fixed-capacity stack scratch (max_slots). Derivatives are exact
/// (forward-mode automatic differentiation, first and second order). Domain
/// errors follow IEEE (NaN/inf); the caller checks finiteness.
class Expression {
 public:
  /// Evaluation slots on the stack; x and y take two. Compilation rejects
  /// larger expressions (far beyond any real curve).
  static constexpr std::size_t max_slots = 512;

  /// Parses and compiles. Throws ExpressionError (column + reason).
  static Expression compile(std::string_view source);

  double value(double x, double y) const noexcept;
  /// Value and exact gradient.
  PlanarGrad eval_grad(double x, double y) const noexcept;
  /// eval_grad at the n points (x[k], y[k]) into value[k], dx[k], dy[k]:
  /// the same bits as n calls of eval_grad, faster for polynomials.
  void eval_grad_batch(std::size_t n, const double* x, const double* y, double* value, double* dx,
                       double* dy) const noexcept;
  /// Value, exact gradient and exact Hessian.
  PlanarHessian eval_hessian(double x, double y) const noexcept;

  /// Whether the source refers to the variable v ('x' or 'y').
  bool uses_variable(char v) const noexcept;
  const std::string& source() const noexcept { return source_; }
  /// Number of tape instructions (after folding and fusion); for tests and
  /// benchmarks.
  std::size_t tape_size() const noexcept { return tape_.size(); }
  /// Whether evaluation takes the polynomial fast path: the expression is a
  /// sum of terms c x^i y^j as written (only constants and monomials are
  /// distributed, sums are never multiplied out, so no new cancellation).
  bool is_polynomial() const noexcept { return !poly_.empty(); }

 private:
  // One tape instruction, 16 bytes: slot[2 + i] = op(slot[a], slot[b], n, c).
  // Slots 0 and 1 hold x and y.
  struct Instr {
    std::uint8_t op = 0;
    std::int16_t n = 0;
    std::uint16_t a = 0;
    std::uint16_t b = 0;
    double c = 0.0;
  };
  // One term c x^i y^j of the polynomial fast path, with the derivative
  // coefficients premultiplied (c i, c j, c i (i-1), ...) and the indices of
  // the lower powers clamped at 0 (their coefficient is then 0).
  struct PolyTerm {
    double c = 0.0, ci = 0.0, cj = 0.0, cii = 0.0, cij = 0.0, cjj = 0.0;
    std::uint8_t i = 0, j = 0, i1 = 0, j1 = 0, i2 = 0, j2 = 0;
  };
  friend class ExpressionCompiler;

  Expression() = default;

  std::string source_;
  std::vector<Instr> tape_;
  std::uint16_t result_ = 0;
  std::vector<PolyTerm> poly_;  // empty: use the tape
  int poly_deg_x_ = 0;
  int poly_deg_y_ = 0;
  bool uses_x_ = false;
  bool uses_y_ = false;
};

}  // namespace perimeter::curve
