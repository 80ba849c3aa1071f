// SPDX-License-Identifier: MIT
// Expression: compile() runs the stages in order (parse, fold, emit, the
// polynomial fast path); the stages are in expression_*.cpp
// (expression_internal.hpp lists them), evaluation in expression_tape.cpp.
#include "perimeter/curve/expression_internal.hpp"

#include <string>
#include <utility>

namespace perimeter::curve {

using namespace detail;

ExpressionError::ExpressionError(std::size_t column, std::string reason)
    : InputError("column " + std::to_string(column) + ": " + reason),
      column_(column),
      reason_(std::move(reason)) {}

Expression ExpressionCompiler::compile(std::string_view source) {
  ExpressionCompiler c(source);
  const std::uint32_t root = c.parse_all();
  c.fold(root);
  c.number_values(root);
  const Operand r = c.emit(root);
  Expression e;
  e.source_ = std::string(source);
  e.result_ = c.slot_of(r);
  e.tape_ = std::move(c.tape_);
  e.uses_x_ = c.uses_x_;
  e.uses_y_ = c.uses_y_;
  if (const auto p = c.to_poly(root)) set_poly(e, *p);
  return e;
}

Expression Expression::compile(std::string_view source) { return ExpressionCompiler::compile(source); }

bool Expression::uses_variable(char v) const noexcept {
  return v == 'x' ? uses_x_ : v == 'y' ? uses_y_ : false;
}

}  // namespace perimeter::curve
