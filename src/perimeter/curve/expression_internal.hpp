// SPDX-License-Identifier: MIT
// The expression compiler's shape, shared by its parts (private to
// perimeter_curve): the tape's opcodes, the built-in functions, and
// ExpressionCompiler, whose members are defined one concept per file:
//   expression_lexer.cpp       tokens (numbers, names, operators)
//   expression_parser.cpp      recursive descent to the AST, with the error messages
//   expression_fold.cpp        constant folding
//   expression_emit.cpp        the AST to the tape, with fused instructions
//   expression_polynomial.cpp  the polynomial fast path: recognition
//   expression_tape.cpp        the interpreter (tape and polynomial) on dual numbers (dual.hpp)
//   expression.cpp             compile(): the stages in order
#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "perimeter/curve/dual.hpp"
#include "perimeter/curve/expression.hpp"

namespace perimeter::curve {

namespace detail {

// Opcodes.

enum class Op : std::uint8_t {
  konst,    // c
  add,      // a + b
  sub,      // a - b
  mul,      // a * b
  div,      // a / b
  neg,      // -a
  add_c,    // a + c
  mul_c,    // c * a
  mul_add,  // a + c * b
  rsub_c,   // c - a
  div_c,    // a / c
  rdiv_c,   // c / a
  sq,       // c * (a * a)
  powi,     // c * a^n, integer n, |n| <= 64
  pow_c,    // a^c, constant non-integer c
  pow_base, // c^a (constant base c, variable exponent a)
  pow,      // a^b
  sin,
  cos,
  tan,
  exp,
  log,
  sqrt,
  tanh,
  atan2,  // atan2(a, b)
};

enum class Fn : std::uint8_t { sin, cos, tan, exp, log, sqrt, tanh, atan2, pow };

}  // namespace detail

// ---------------------------------------------------------------------------
// ExpressionCompiler: parser -> AST -> constant folding -> tape with fused ops. Also
// hosts the interpreter, which needs Expression::Instr.

class ExpressionCompiler {
 public:
  using Instr = Expression::Instr;

  template <int K>
  static detail::Jet<K> run(const Expression& e, double x, double y) noexcept;
  template <int K>
  [[gnu::always_inline]] static inline detail::Jet<K> run_poly(const Expression& e, double x,
                                                              double y) noexcept;
  template <int K>
  static detail::Jet<K> eval(const Expression& e, double x, double y) noexcept {
    return e.poly_.empty() ? run<K>(e, x, y) : run_poly<K>(e, x, y);
  }

  static Expression compile(std::string_view source);

  /// The polynomial fast path's largest degree in x and in y.
  static constexpr int kMaxPolyDegree = 16;

 private:
  enum class Kind : std::uint8_t { konst, var_x, var_y, neg, add, sub, mul, div, pow, call };

  struct Node {
    Kind kind = Kind::konst;
    detail::Fn fn = detail::Fn::sin;
    std::uint32_t a = 0, b = 0;
    double value = 0.0;
    std::size_t column = 1;
    int depth = 1;
  };

  enum class Tok : std::uint8_t { number, name, op, lparen, rparen, comma, end };

  struct Token {
    Tok kind = Tok::end;
    std::size_t begin = 0;  // 0-based offset
    std::string_view text;
    double number = 0.0;
  };

  // Depth limits keep compile-time recursion small (stack safety on any
  // thread); real curves nest a handful of levels.
  static constexpr int kMaxParseDepth = 256;
  static constexpr int kMaxTreeDepth = 1024;

  explicit ExpressionCompiler(std::string_view src) : src_(src) {}

  // -- lexer (expression_lexer.cpp) --
  [[noreturn]] void fail(std::size_t offset, std::string reason) const {
    throw ExpressionError(offset + 1, std::move(reason));
  }

  static bool is_space(char c) {
    return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v';
  }
  static bool is_digit(char c) { return c >= '0' && c <= '9'; }
  static bool is_alpha(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }

  const Token& peek() {
    if (!have_tok_) {
      tok_ = lex();
      have_tok_ = true;
    }
    return tok_;
  }

  Token next() {
    peek();
    have_tok_ = false;
    prev_ = tok_;
    return tok_;
  }

  Token lex();
  Token lex_number(std::size_t i);
  static std::string describe(const Token& t);

  // -- parser (recursive descent, expression_parser.cpp) --
  std::uint32_t add_node(Node n);
  std::uint32_t binary(Kind k, std::uint32_t a, std::uint32_t b, std::size_t offset);
  std::uint32_t parse_all();
  std::uint32_t parse_expr();
  std::uint32_t parse_term();
  std::uint32_t parse_unary();
  std::uint32_t parse_power();
  [[noreturn]] void fail_expected_operand(const Token& t);
  static std::string lowercase(std::string_view s);
  static std::string case_hint(std::string_view name);
  std::uint32_t parse_primary();

  // -- constant folding (expression_fold.cpp) --
  static std::optional<int> small_integer(double c);
  static double apply(Kind k, detail::Fn fn, double a, double b);
  static bool binary_kind(const Node& n);
  bool is_const(std::uint32_t i) const { return nodes_[i].kind == Kind::konst; }
  void fold(std::uint32_t i);

  // -- emission (expression_emit.cpp) --
  // Operand of an instruction: a slot or a folded constant.
  struct Operand {
    bool is_const;
    double c;
    std::uint16_t slot;
  };

  Operand emit_instr(detail::Op op, std::uint16_t a, std::uint16_t b, double c, int n = 0);
  // Common subexpressions (value numbering): an instruction already on the
  // tape with the same opcode, operands, constant (bit for bit) and power is
  // not emitted again; its slot is reused and marked shared. Each slot's
  // value is a pure function of its instruction and operands, so the tape
  // computes the same bits with fewer instructions (a fitted curve repeats
  // its scaled coordinates dozens of times). The in-place rewrites below
  // (fusions into the last producer) apply only to unshared slots, and drop
  // the rewritten slot from the table.
  struct InstrKey {
    std::uint8_t op;
    std::int16_t n;
    std::uint16_t a, b;
    std::uint64_t c_bits;
    bool operator==(const InstrKey&) const = default;
  };
  struct InstrKeyHash {
    std::size_t operator()(const InstrKey& k) const noexcept {
      std::uint64_t h = k.c_bits * 0x9E3779B97F4A7C15ull;
      h ^= (static_cast<std::uint64_t>(k.op) << 48) ^ (static_cast<std::uint64_t>(static_cast<std::uint16_t>(k.n)) << 32) ^
           (static_cast<std::uint64_t>(k.a) << 16) ^ k.b;
      return static_cast<std::size_t>(h ^ (h >> 29));
    }
  };
  static InstrKey key_of(const Instr& in);
  std::uint16_t slot_of(const Operand& o);
  Instr* last_producer(std::uint16_t s);
  static bool has_op(const Instr* in, detail::Op op);
  Operand emit_scale(std::uint16_t a, double c);
  Operand emit(std::uint32_t i);
  Operand emit_node(std::uint32_t i);

  // Value numbering of the folded tree before emission (expression_emit.cpp):
  // structurally equal subtrees (same kind, function, constant bit for bit,
  // equal children) get one canonical node. A canonical node with more than
  // one consumer is emitted once, its slot marked shared at once, so that no
  // consumer fuses into it (the instruction-level table above cannot see a
  // repeated subtree whose first copy a fusion rewrote: a sum of Gaussians
  // on a grid repeats each exp(-(y - b_j)^2 g) once per column). The tape
  // computes the same bits (every fusion is exact) with fewer instructions.
  struct NodeKey {
    std::uint8_t kind, fn;
    std::uint64_t value_bits;
    std::uint32_t a, b;
    bool operator==(const NodeKey&) const = default;
  };
  struct NodeKeyHash {
    std::size_t operator()(const NodeKey& k) const noexcept {
      std::uint64_t h = k.value_bits * 0x9E3779B97F4A7C15ull;
      h ^= (static_cast<std::uint64_t>(k.kind) << 56) ^ (static_cast<std::uint64_t>(k.fn) << 48) ^
           (static_cast<std::uint64_t>(k.a) * 0xC2B2AE3D27D4EB4Full) ^ k.b;
      return static_cast<std::size_t>(h ^ (h >> 31));
    }
  };
  static std::pair<std::uint32_t, std::uint32_t> children_of(const Node& n);
  std::uint32_t canonical(std::uint32_t i);
  void number_values(std::uint32_t root);
  std::vector<std::uint32_t> canon_;  // per node: its canonical node (UINT32_MAX: not yet numbered)
  std::vector<std::uint32_t> refs_;   // per canonical node: its consumers (the root counts one)
  std::vector<std::optional<Operand>> memo_;  // per canonical node with refs > 1: its emitted operand
  std::unordered_map<NodeKey, std::uint32_t, NodeKeyHash> canon_of_;

  // -- polynomial fast path (recognised in expression_polynomial.cpp, run in expression_tape.cpp) --
  static constexpr std::size_t kMaxPolyTerms = 32;

  struct Term {
    double c;
    int i, j;
  };
  using Poly = std::vector<Term>;

  static void add_term(Poly& p, const Term& t);
  std::optional<Poly> to_poly(std::uint32_t i) const;
  static void set_poly(Expression& e, const Poly& p);

  std::string_view src_;
  std::size_t pos_ = 0;
  Token tok_;
  Token prev_;
  bool have_tok_ = false;
  int parse_depth_ = 0;
  std::vector<Node> nodes_;
  std::vector<Instr> tape_;
  std::unordered_map<InstrKey, std::uint16_t, InstrKeyHash> emitted_;  // instruction -> its slot (CSE)
  std::vector<bool> shared_;  // per tape index: the slot has more than one consumer
  bool uses_x_ = false;
  bool uses_y_ = false;
};

}  // namespace perimeter::curve
