// SPDX-License-Identifier: MIT
// The polynomial fast path, recognition: whether the AST is a sum of terms
// c x^i y^j as written, and its terms with premultiplied derivative
// coefficients (evaluated by run_poly in expression_tape.cpp).
#include "perimeter/curve/expression_internal.hpp"

#include <algorithm>

namespace perimeter::curve {

using namespace detail;

void ExpressionCompiler::add_term(Poly& p, const Term& t) {
  for (Term& u : p)
    if (u.i == t.i && u.j == t.j) {
      u.c += t.c;  // like terms merge (coefficient sum)
      return;
    }
  p.push_back(t);
}

// The polynomial of node i, or nullopt when it is not a sum of monomials
// as written: a product may distribute a single term over a sum, but two
// sums are never multiplied out, and powers apply to single terms only.
std::optional<ExpressionCompiler::Poly> ExpressionCompiler::to_poly(std::uint32_t i) const {
  const Node& n = nodes_[i];
  const auto fits = [](const Poly& p) -> std::optional<Poly> {
    if (p.size() > kMaxPolyTerms) return std::nullopt;
    for (const Term& t : p)
      if (t.i > kMaxPolyDegree || t.j > kMaxPolyDegree) return std::nullopt;
    return p;
  };
  switch (n.kind) {
    case Kind::konst: return Poly{{n.value, 0, 0}};
    case Kind::var_x: return Poly{{1.0, 1, 0}};
    case Kind::var_y: return Poly{{1.0, 0, 1}};
    case Kind::neg: {
      auto p = to_poly(n.a);
      if (!p) return std::nullopt;
      for (Term& t : *p) t.c = -t.c;
      return p;
    }
    case Kind::add:
    case Kind::sub: {
      auto p = to_poly(n.a);
      auto q = to_poly(n.b);
      if (!p || !q) return std::nullopt;
      for (Term t : *q) {
        if (n.kind == Kind::sub) t.c = -t.c;
        add_term(*p, t);
      }
      return fits(*p);
    }
    case Kind::mul: {
      auto p = to_poly(n.a);
      auto q = to_poly(n.b);
      if (!p || !q || (p->size() > 1 && q->size() > 1)) return std::nullopt;
      Poly r;
      for (const Term& t : *p)
        for (const Term& u : *q) add_term(r, {t.c * u.c, t.i + u.i, t.j + u.j});
      return fits(r);
    }
    case Kind::div: {
      if (!is_const(n.b)) return std::nullopt;
      auto p = to_poly(n.a);
      if (!p) return std::nullopt;
      for (Term& t : *p) t.c = t.c / nodes_[n.b].value;
      return p;
    }
    case Kind::pow: {
      if (!is_const(n.b)) return std::nullopt;
      const auto k = small_integer(nodes_[n.b].value);
      if (!k || *k < 0) return std::nullopt;
      auto p = to_poly(n.a);
      if (!p) return std::nullopt;
      if (*k == 1) return p;
      if (p->size() != 1) return std::nullopt;
      const Term t = p->front();
      return fits(Poly{{ipow(t.c, *k), t.i * *k, t.j * *k}});
    }
    default: return std::nullopt;
  }
}

void ExpressionCompiler::set_poly(Expression& e, const Poly& p) {
  for (const Term& t : p) {
    Expression::PolyTerm pt;
    pt.c = t.c;
    pt.ci = t.c * t.i;
    pt.cj = t.c * t.j;
    pt.cii = t.c * (t.i * (t.i - 1));
    pt.cij = t.c * (t.i * t.j);
    pt.cjj = t.c * (t.j * (t.j - 1));
    pt.i = static_cast<std::uint8_t>(t.i);
    pt.j = static_cast<std::uint8_t>(t.j);
    pt.i1 = static_cast<std::uint8_t>(std::max(t.i - 1, 0));
    pt.j1 = static_cast<std::uint8_t>(std::max(t.j - 1, 0));
    pt.i2 = static_cast<std::uint8_t>(std::max(t.i - 2, 0));
    pt.j2 = static_cast<std::uint8_t>(std::max(t.j - 2, 0));
    e.poly_.push_back(pt);
    e.poly_deg_x_ = std::max(e.poly_deg_x_, t.i);
    e.poly_deg_y_ = std::max(e.poly_deg_y_, t.j);
  }
}

}  // namespace perimeter::curve
