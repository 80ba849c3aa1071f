// SPDX-License-Identifier: MIT
// Constant folding of the expression AST: every constant subtree is folded
// with the same double arithmetic as the tape.
#include "perimeter/curve/expression_internal.hpp"

#include <cmath>

namespace perimeter::curve {

using namespace detail;

// Folds every constant subtree with the same double arithmetic as the tape.
std::optional<int> ExpressionCompiler::small_integer(double c) {
  if (c == std::trunc(c) && std::fabs(c) <= 64.0) return static_cast<int>(c);
  return std::nullopt;
}

double ExpressionCompiler::apply(Kind k, Fn fn, double a, double b) {
  switch (k) {
    case Kind::neg: return -a;
    case Kind::add: return a + b;
    case Kind::sub: return a - b;
    case Kind::mul: return a * b;
    case Kind::div: return a / b;
    case Kind::pow: {
      if (const auto n = small_integer(b)) return ipow(a, *n);
      return std::pow(a, b);
    }
    case Kind::call:
      switch (fn) {
        case Fn::sin: return std::sin(a);
        case Fn::cos: return std::cos(a);
        case Fn::tan: return std::tan(a);
        case Fn::exp: return std::exp(a);
        case Fn::log: return std::log(a);
        case Fn::sqrt: return std::sqrt(a);
        case Fn::tanh: return std::tanh(a);
        case Fn::atan2: return std::atan2(a, b);
        case Fn::pow: return std::pow(a, b);
      }
      break;
    default: break;
  }
  return a;
}

bool ExpressionCompiler::binary_kind(const Node& n) {
  return n.kind == Kind::add || n.kind == Kind::sub || n.kind == Kind::mul ||
         n.kind == Kind::div || n.kind == Kind::pow ||
         (n.kind == Kind::call && (n.fn == Fn::atan2 || n.fn == Fn::pow));
}

void ExpressionCompiler::fold(std::uint32_t i) {
  Node& n = nodes_[i];
  if (n.kind == Kind::konst || n.kind == Kind::var_x || n.kind == Kind::var_y) return;
  const bool two = binary_kind(n);
  fold(n.a);
  if (two) fold(n.b);
  Node& m = nodes_[i];  // no reallocation here, but keep the reference fresh
  if (is_const(m.a) && (!two || is_const(m.b))) {
    m.value = apply(m.kind, m.fn, nodes_[m.a].value, two ? nodes_[m.b].value : 0.0);
    m.kind = Kind::konst;
  } else if (m.kind == Kind::pow && is_const(m.b) && nodes_[m.b].value == 0.0) {
    // a^0 = 1 for every a (IEEE pow), with derivative exactly 0.
    m.kind = Kind::konst;
    m.value = 1.0;
  }
}

}  // namespace perimeter::curve
