// SPDX-License-Identifier: MIT
// Tape emission: the folded AST to the flat tape of Expression::Instr, with
// fused instructions (scales, a + c b, integer powers) where exact.
#include "perimeter/curve/expression_internal.hpp"

#include <cstdint>
#include <cstring>
#include <string>
#include <utility>

namespace perimeter::curve {

using namespace detail;

ExpressionCompiler::InstrKey ExpressionCompiler::key_of(const Instr& in) {
  std::uint64_t bits = 0;
  std::memcpy(&bits, &in.c, sizeof bits);  // bit for bit: 0.0 and -0.0, NaN payloads stay apart
  return {in.op, in.n, in.a, in.b, bits};
}

ExpressionCompiler::Operand ExpressionCompiler::emit_instr(Op op, std::uint16_t a, std::uint16_t b, double c, int n) {
  Instr in;
  in.op = static_cast<std::uint8_t>(op);
  in.a = a;
  in.b = b;
  in.c = c;
  in.n = static_cast<std::int16_t>(n);
  const InstrKey key = key_of(in);
  if (const auto it = emitted_.find(key); it != emitted_.end()) {
    shared_[static_cast<std::size_t>(it->second) - 2] = true;  // a second consumer: no rewrite in place from now on
    return {false, 0.0, it->second};
  }
  if (tape_.size() + 2 >= Expression::max_slots)
    fail(0, "expression too large: it needs more than " +
                std::to_string(Expression::max_slots) +
                " evaluation slots (the fixed scratch of the control loop)");
  tape_.push_back(in);
  shared_.push_back(false);
  const auto slot = static_cast<std::uint16_t>(tape_.size() + 1);
  emitted_.emplace(key, slot);
  return {false, 0.0, slot};
}

std::uint16_t ExpressionCompiler::slot_of(const Operand& o) {
  if (!o.is_const) return o.slot;
  return emit_instr(Op::konst, 0, 0, o.c).slot;
}

// The instruction that produced slot s if it is the last one emitted and s
// has one consumer (the caller), so that it may be rewritten in place; the
// caller may rewrite it, so it leaves the CSE table (its slot is then no
// longer what the old instruction computes).
ExpressionCompiler::Instr* ExpressionCompiler::last_producer(std::uint16_t s) {
  if (s < 2 || tape_.empty() || s != tape_.size() + 1 || shared_.back()) return nullptr;
  emitted_.erase(key_of(tape_.back()));
  return &tape_.back();
}

bool ExpressionCompiler::has_op(const Instr* in, Op op) {
  return in != nullptr && in->op == static_cast<std::uint8_t>(op);
}

// c * a, absorbing the scale into the producer when exact (its scale is 1).
ExpressionCompiler::Operand ExpressionCompiler::emit_scale(std::uint16_t a, double c) {
  Instr* p = last_producer(a);
  if ((has_op(p, Op::sq) || has_op(p, Op::powi)) && p->c == 1.0) {
    p->c = c;  // c * (1 * v) == c * v exactly
    return {false, 0.0, a};
  }
  return emit_instr(Op::mul_c, a, 0, c);
}

// The children of a node (UINT32_MAX: none).
std::pair<std::uint32_t, std::uint32_t> ExpressionCompiler::children_of(const Node& n) {
  constexpr std::uint32_t none = UINT32_MAX;
  switch (n.kind) {
    case Kind::konst:
    case Kind::var_x:
    case Kind::var_y: return {none, none};
    case Kind::neg: return {n.a, none};
    case Kind::call: return {n.a, n.fn == Fn::atan2 ? n.b : none};
    default: return {n.a, n.b};
  }
}

std::uint32_t ExpressionCompiler::canonical(std::uint32_t i) {
  if (canon_[i] != UINT32_MAX) return canon_[i];
  const Node& n = nodes_[i];
  const auto [a, b] = children_of(n);
  NodeKey key{static_cast<std::uint8_t>(n.kind), static_cast<std::uint8_t>(n.fn), 0,
              a == UINT32_MAX ? a : canonical(a), b == UINT32_MAX ? b : canonical(b)};
  if (n.kind == Kind::konst) std::memcpy(&key.value_bits, &n.value, sizeof key.value_bits);
  if (n.kind != Kind::call) key.fn = 0;  // only a call's function is part of it
  canon_[i] = canon_of_.emplace(key, i).first->second;
  return canon_[i];
}

void ExpressionCompiler::number_values(std::uint32_t root) {
  canon_.assign(nodes_.size(), UINT32_MAX);
  refs_.assign(nodes_.size(), 0);
  memo_.assign(nodes_.size(), std::nullopt);
  // Consumers per canonical node, each canonical subtree walked once (a DAG).
  std::vector<std::uint32_t> stack{root};
  while (!stack.empty()) {
    const std::uint32_t i = stack.back();
    stack.pop_back();
    const std::uint32_t c = canonical(i);
    if (refs_[c]++ > 0) continue;
    const Node& n = nodes_[c];
    const auto [a, b] = children_of(n);
    if (a != UINT32_MAX) stack.push_back(a);
    if (b != UINT32_MAX) stack.push_back(b);
  }
}

ExpressionCompiler::Operand ExpressionCompiler::emit(std::uint32_t i) {
  const std::uint32_t c = canon_[i];
  if (memo_[c]) return *memo_[c];
  const Operand r = emit_node(c);
  if (refs_[c] > 1) {
    if (!r.is_const && r.slot >= 2) shared_[static_cast<std::size_t>(r.slot) - 2] = true;
    memo_[c] = r;
  }
  return r;
}

ExpressionCompiler::Operand ExpressionCompiler::emit_node(std::uint32_t i) {
  const Node n = nodes_[i];
  switch (n.kind) {
    case Kind::konst: return {true, n.value, 0};
    case Kind::var_x: return {false, 0.0, 0};
    case Kind::var_y: return {false, 0.0, 1};
    case Kind::neg: {
      const Operand a = emit(n.a);
      Instr* p = last_producer(a.slot);
      // -(c v) == (-c) v exactly: flip the producer's scale.
      if (has_op(p, Op::mul_c) || has_op(p, Op::sq) || has_op(p, Op::powi)) {
        p->c = -p->c;
        return a;
      }
      return emit_instr(Op::neg, a.slot, 0, 0.0);
    }
    case Kind::add: {
      const Operand a = emit(n.a);
      const Operand b = emit(n.b);
      if (b.is_const) return emit_instr(Op::add_c, a.slot, 0, b.c);
      if (a.is_const) return emit_instr(Op::add_c, b.slot, 0, a.c);  // c + v == v + c
      if (Instr* p = last_producer(b.slot); has_op(p, Op::mul_c)) {
        *p = Instr{static_cast<std::uint8_t>(Op::mul_add), 0, a.slot, p->a, p->c};
        return b;
      }
      return emit_instr(Op::add, a.slot, b.slot, 0.0);
    }
    case Kind::sub: {
      const Operand a = emit(n.a);
      const Operand b = emit(n.b);
      if (b.is_const) return emit_instr(Op::add_c, a.slot, 0, -b.c);  // v - c == v + (-c)
      if (a.is_const) return emit_instr(Op::rsub_c, b.slot, 0, a.c);
      if (Instr* p = last_producer(b.slot); has_op(p, Op::mul_c)) {
        *p = Instr{static_cast<std::uint8_t>(Op::mul_add), 0, a.slot, p->a, -p->c};
        return b;
      }
      return emit_instr(Op::sub, a.slot, b.slot, 0.0);
    }
    case Kind::mul: {
      const Operand a = emit(n.a);
      const Operand b = emit(n.b);
      if (b.is_const) return emit_scale(a.slot, b.c);
      if (a.is_const) return emit_scale(b.slot, a.c);
      if (a.slot == b.slot && a.slot < 2) return emit_instr(Op::sq, a.slot, 0, 1.0);  // x*x
      return emit_instr(Op::mul, a.slot, b.slot, 0.0);
    }
    case Kind::div: {
      const Operand a = emit(n.a);
      const Operand b = emit(n.b);
      if (b.is_const) return emit_instr(Op::div_c, a.slot, 0, b.c);
      if (a.is_const) return emit_instr(Op::rdiv_c, b.slot, 0, a.c);
      return emit_instr(Op::div, a.slot, b.slot, 0.0);
    }
    case Kind::pow: {
      const Operand a = emit(n.a);
      const Operand b = emit(n.b);
      if (b.is_const) {
        if (const auto k = small_integer(b.c)) {
          if (*k == 1) return a;
          if (*k == 2) return emit_instr(Op::sq, a.slot, 0, 1.0);
          return emit_instr(Op::powi, a.slot, 0, 1.0, *k);  // k != 0: folded
        }
        return emit_instr(Op::pow_c, a.slot, 0, b.c);
      }
      if (a.is_const) return emit_instr(Op::pow_base, b.slot, 0, a.c);
      return emit_instr(Op::pow, a.slot, b.slot, 0.0);
    }
    case Kind::call: {
      if (n.fn == Fn::atan2) {
        const Operand a = emit(n.a);
        const std::uint16_t sa = slot_of(a);
        const Operand b = emit(n.b);
        return emit_instr(Op::atan2, sa, slot_of(b), 0.0);
      }
      const Operand a = emit(n.a);
      Op op = Op::sin;
      switch (n.fn) {
        case Fn::sin: op = Op::sin; break;
        case Fn::cos: op = Op::cos; break;
        case Fn::tan: op = Op::tan; break;
        case Fn::exp: op = Op::exp; break;
        case Fn::log: op = Op::log; break;
        case Fn::sqrt: op = Op::sqrt; break;
        case Fn::tanh: op = Op::tanh; break;
        default: break;
      }
      return emit_instr(op, a.slot, 0, 0.0);
    }
  }
  return {true, 0.0, 0};
}

}  // namespace perimeter::curve
