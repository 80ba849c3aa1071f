// SPDX-License-Identifier: MIT
#include "perimeter/curve/expression.hpp"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <optional>
#include <system_error>
#include <utility>

namespace perimeter::curve {

ExpressionError::ExpressionError(std::size_t column, std::string reason)
    : InputError("column " + std::to_string(column) + ": " + reason),
      column_(column),
      reason_(std::move(reason)) {}

namespace {

// ---------------------------------------------------------------------------
// Jets: value, gradient (K >= 1) and Hessian (K == 2) with respect to (x, y).
// One interpreter template serves value(), eval_grad() and eval_hessian(); the
// value is computed by the same code in all three, so they agree bit for bit.

template <int K>
struct Jet;
template <>
struct Jet<0> {
  double v;
};
template <>
struct Jet<1> {
  double v, dx, dy;
};
template <>
struct Jet<2> {
  double v, dx, dy, xx, xy, yy;
};

template <int K>
Jet<K> variable(double value, int which) noexcept {
  if constexpr (K == 0) {
    return {value};
  } else if constexpr (K == 1) {
    return {value, which == 0 ? 1.0 : 0.0, which == 0 ? 0.0 : 1.0};
  } else {
    return {value, which == 0 ? 1.0 : 0.0, which == 0 ? 0.0 : 1.0, 0.0, 0.0, 0.0};
  }
}

template <int K>
Jet<K> constant(double c) noexcept {
  if constexpr (K == 0) {
    return {c};
  } else if constexpr (K == 1) {
    return {c, 0.0, 0.0};
  } else {
    return {c, 0.0, 0.0, 0.0, 0.0, 0.0};
  }
}

// Applies a linear map f field by field (add, sub, neg, scale).
template <int K, class F>
Jet<K> map1(const Jet<K>& a, F f) noexcept {
  if constexpr (K == 0) {
    return {f(a.v)};
  } else if constexpr (K == 1) {
    return {f(a.v), f(a.dx), f(a.dy)};
  } else {
    return {f(a.v), f(a.dx), f(a.dy), f(a.xx), f(a.xy), f(a.yy)};
  }
}

template <int K, class F>
Jet<K> map2(const Jet<K>& a, const Jet<K>& b, F f) noexcept {
  if constexpr (K == 0) {
    return {f(a.v, b.v)};
  } else if constexpr (K == 1) {
    return {f(a.v, b.v), f(a.dx, b.dx), f(a.dy, b.dy)};
  } else {
    return {f(a.v, b.v),   f(a.dx, b.dx), f(a.dy, b.dy),
            f(a.xx, b.xx), f(a.xy, b.xy), f(a.yy, b.yy)};
  }
}

// r = f(a) given f, f' and f'' at a.v (chain rule; f2 unused below K == 2).
template <int K>
Jet<K> chain1(const Jet<K>& a, double f0, double f1, double f2) noexcept {
  if constexpr (K == 0) {
    (void)f1;
    (void)f2;
    return {f0};
  } else if constexpr (K == 1) {
    (void)f2;
    return {f0, f1 * a.dx, f1 * a.dy};
  } else {
    return {f0,
            f1 * a.dx,
            f1 * a.dy,
            f1 * a.xx + f2 * (a.dx * a.dx),
            f1 * a.xy + f2 * (a.dx * a.dy),
            f1 * a.yy + f2 * (a.dy * a.dy)};
  }
}

// r = f(a, b) given the partials of f at (a.v, b.v).
struct Partials2 {
  double f, fa, fb, faa, fab, fbb;
};

template <int K>
Jet<K> chain2(const Jet<K>& a, const Jet<K>& b, const Partials2& p) noexcept {
  if constexpr (K == 0) {
    return {p.f};
  } else if constexpr (K == 1) {
    return {p.f, p.fa * a.dx + p.fb * b.dx, p.fa * a.dy + p.fb * b.dy};
  } else {
    const auto h = [&](double ah, double bh, double ai, double aj, double bi, double bj) {
      return p.fa * ah + p.fb * bh + p.faa * (ai * aj) + p.fab * (ai * bj + aj * bi) +
             p.fbb * (bi * bj);
    };
    return {p.f,
            p.fa * a.dx + p.fb * b.dx,
            p.fa * a.dy + p.fb * b.dy,
            h(a.xx, b.xx, a.dx, a.dx, b.dx, b.dx),
            h(a.xy, b.xy, a.dx, a.dy, b.dx, b.dy),
            h(a.yy, b.yy, a.dy, a.dy, b.dy, b.dy)};
  }
}

template <int K>
Jet<K> mul(const Jet<K>& a, const Jet<K>& b) noexcept {
  if constexpr (K == 0) {
    return {a.v * b.v};
  } else if constexpr (K == 1) {
    return {a.v * b.v, a.dx * b.v + a.v * b.dx, a.dy * b.v + a.v * b.dy};
  } else {
    return {a.v * b.v,
            a.dx * b.v + a.v * b.dx,
            a.dy * b.v + a.v * b.dy,
            a.xx * b.v + 2.0 * (a.dx * b.dx) + a.v * b.xx,
            a.xy * b.v + (a.dx * b.dy + a.dy * b.dx) + a.v * b.xy,
            a.yy * b.v + 2.0 * (a.dy * b.dy) + a.v * b.yy};
  }
}

// r = a / b: from a = r b, r' = (a' - r b') / b and
// r'' = (a'' - r' b'^T - b' r'^T - r b'') / b.
template <int K>
Jet<K> div(const Jet<K>& a, const Jet<K>& b) noexcept {
  const double r = a.v / b.v;
  if constexpr (K == 0) {
    return {r};
  } else {
    const double inv = 1.0 / b.v;
    const double gx = (a.dx - r * b.dx) * inv;
    const double gy = (a.dy - r * b.dy) * inv;
    if constexpr (K == 1) {
      return {r, gx, gy};
    } else {
      return {r,
              gx,
              gy,
              (a.xx - 2.0 * (gx * b.dx) - r * b.xx) * inv,
              (a.xy - (gx * b.dy + gy * b.dx) - r * b.xy) * inv,
              (a.yy - 2.0 * (gy * b.dy) - r * b.yy) * inv};
    }
  }
}

// a^m for m >= 0 by binary exponentiation (exact sequence of products, the
// same in every evaluation path and in constant folding).
double ipow_nonneg(double a, int m) noexcept {
  double r = 1.0;
  double base = a;
  for (;;) {
    if (m & 1) r *= base;
    m >>= 1;
    if (m == 0) return r;
    base *= base;
  }
}

double ipow(double a, int n) noexcept {
  return n >= 0 ? ipow_nonneg(a, n) : 1.0 / ipow_nonneg(a, -n);
}

// ---------------------------------------------------------------------------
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

struct FnInfo {
  const char* name;
  Fn fn;
  int arity;
};

constexpr FnInfo kFunctions[] = {
    {"sin", Fn::sin, 1},   {"cos", Fn::cos, 1},   {"tan", Fn::tan, 1},
    {"exp", Fn::exp, 1},   {"log", Fn::log, 1},   {"sqrt", Fn::sqrt, 1},
    {"tanh", Fn::tanh, 1}, {"atan2", Fn::atan2, 2}, {"pow", Fn::pow, 2},
};

const FnInfo* find_function(std::string_view name) {
  for (const FnInfo& f : kFunctions)
    if (name == f.name) return &f;
  return nullptr;
}

constexpr const char* kFunctionList =
    "sin, cos, tan, exp, log, sqrt, tanh (one argument), atan2(y, x) and pow(a, b)";

}  // namespace

// ---------------------------------------------------------------------------
// ExpressionCompiler: parser -> AST -> constant folding -> tape with fused ops. Also
// hosts the interpreter, which needs Expression::Instr.

class ExpressionCompiler {
 public:
  using Instr = Expression::Instr;

  template <int K>
  static Jet<K> run(const Expression& e, double x, double y) noexcept;
  template <int K>
  [[gnu::always_inline]] static inline Jet<K> run_poly(const Expression& e, double x,
                                                      double y) noexcept;
  template <int K>
  static Jet<K> eval(const Expression& e, double x, double y) noexcept {
    return e.poly_.empty() ? run<K>(e, x, y) : run_poly<K>(e, x, y);
  }

  static Expression compile(std::string_view source);

 private:
  enum class Kind : std::uint8_t { konst, var_x, var_y, neg, add, sub, mul, div, pow, call };

  struct Node {
    Kind kind = Kind::konst;
    Fn fn = Fn::sin;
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

  // -- lexer --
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

  Token lex() {
    std::size_t i = pos_;
    while (i < src_.size() && is_space(src_[i])) ++i;
    Token t;
    t.begin = i;
    if (i == src_.size()) {
      pos_ = i;
      t.kind = Tok::end;
      return t;
    }
    const char c = src_[i];
    if (is_digit(c) || c == '.') return lex_number(i);
    if (is_alpha(c)) {
      std::size_t j = i + 1;
      while (j < src_.size() && (is_alpha(src_[j]) || is_digit(src_[j]))) ++j;
      t.kind = Tok::name;
      t.text = src_.substr(i, j - i);
      pos_ = j;
      return t;
    }
    t.text = src_.substr(i, 1);
    pos_ = i + 1;
    switch (c) {
      case '+': case '-': case '*': case '/': case '^': t.kind = Tok::op; return t;
      case '(': t.kind = Tok::lparen; return t;
      case ')': t.kind = Tok::rparen; return t;
      case ',': t.kind = Tok::comma; return t;
      default: break;
    }
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u >= 0x7f) {
      char hex[8];
      std::snprintf(hex, sizeof hex, "0x%02X", u);
      fail(i, std::string("unexpected byte ") + hex +
                  " (expressions are plain ASCII: numbers, x, y, pi, + - * / ^, "
                  "parentheses and functions)");
    }
    std::string reason = std::string("unexpected character `") + c + "`";
    if (c == '=' || c == '<' || c == '>')
      reason += " (an expression is a function of x and y, not an equation: write only its "
                "left-hand side)";
    else if (c == '[' || c == '{')
      reason += " (only round parentheses group)";
    else
      reason += " (allowed: numbers, x, y, pi, + - * / ^, parentheses, commas and functions)";
    fail(i, reason);
  }

  Token lex_number(std::size_t i) {
    std::size_t j = i;
    std::size_t digits = 0;
    while (j < src_.size() && is_digit(src_[j])) ++j, ++digits;
    if (j < src_.size() && src_[j] == '.') {
      ++j;
      while (j < src_.size() && is_digit(src_[j])) ++j, ++digits;
    }
    if (digits == 0) fail(i, "malformed number `.`: expected digits before or after the point");
    if (j < src_.size() && (src_[j] == 'e' || src_[j] == 'E')) {
      std::size_t k = j + 1;
      if (k < src_.size() && (src_[k] == '+' || src_[k] == '-')) ++k;
      if (k >= src_.size() || !is_digit(src_[k]))
        fail(i, "malformed number `" + std::string(src_.substr(i, k - i)) +
                    "`: the exponent needs digits (e.g. 2.5e-3)");
      while (k < src_.size() && is_digit(src_[k])) ++k;
      j = k;
    }
    if (j < src_.size() && src_[j] == '.')
      fail(i, "malformed number `" + std::string(src_.substr(i, j + 1 - i)) +
                  "`: a number has at most one decimal point");
    Token t;
    t.kind = Tok::number;
    t.begin = i;
    t.text = src_.substr(i, j - i);
    pos_ = j;
    // from_chars: locale-independent, correctly rounded.
    const auto res = std::from_chars(t.text.data(), t.text.data() + t.text.size(), t.number);
    if (res.ec == std::errc::result_out_of_range || !std::isfinite(t.number))
      fail(i, "number `" + std::string(t.text) +
                  "` is out of range (a double holds magnitudes from about 4.9e-324 to 1.8e308)");
    if (res.ec != std::errc() || res.ptr != t.text.data() + t.text.size())
      fail(i, "malformed number `" + std::string(t.text) + "`");
    return t;
  }

  static std::string describe(const Token& t) {
    if (t.kind == Tok::end) return "the end of the expression";
    // Appended piecewise: g++ 12 warns falsely (-Wrestrict) on "`" + string.
    std::string r;
    r += '`';
    r.append(t.text);
    r += '`';
    return r;
  }

  // -- parser (recursive descent) --
  std::uint32_t add_node(Node n) {
    int d = 0;
    switch (n.kind) {
      case Kind::konst: case Kind::var_x: case Kind::var_y: break;
      case Kind::neg: d = nodes_[n.a].depth; break;
      case Kind::call:
        d = nodes_[n.a].depth;
        if (n.fn == Fn::atan2 || n.fn == Fn::pow) d = std::max(d, nodes_[n.b].depth);
        break;
      default: d = std::max(nodes_[n.a].depth, nodes_[n.b].depth); break;
    }
    n.depth = d + 1;
    if (n.depth > kMaxTreeDepth)
      fail(n.column - 1, "expression too deeply nested (more than " +
                             std::to_string(kMaxTreeDepth) + " levels of operations)");
    nodes_.push_back(n);
    return static_cast<std::uint32_t>(nodes_.size() - 1);
  }

  std::uint32_t binary(Kind k, std::uint32_t a, std::uint32_t b, std::size_t offset) {
    Node n;
    n.kind = k;
    n.a = a;
    n.b = b;
    n.column = offset + 1;
    return add_node(n);
  }

  std::uint32_t parse_all() {
    if (peek().kind == Tok::end) fail(0, "empty expression");
    const std::uint32_t root = parse_expr();
    const Token& t = peek();
    if (t.kind != Tok::end) {
      if (t.kind == Tok::rparen) fail(t.begin, "unmatched `)`: no `(` is open here");
      if (t.kind == Tok::comma) fail(t.begin, "unexpected `,` outside a function's argument list");
      std::string reason =
          "expected an operator (+ - * / ^) or the end of the expression, found " + describe(t);
      if (t.kind == Tok::number || t.kind == Tok::name || t.kind == Tok::lparen)
        reason += " (implicit multiplication is not supported: write `*`)";
      fail(t.begin, reason);
    }
    return root;
  }

  // expr := term (('+' | '-') term)*
  std::uint32_t parse_expr() {
    std::uint32_t lhs = parse_term();
    for (;;) {
      const Token& t = peek();
      if (t.kind != Tok::op || (t.text[0] != '+' && t.text[0] != '-')) return lhs;
      const Token op = next();
      const std::uint32_t rhs = parse_term();
      lhs = binary(op.text[0] == '+' ? Kind::add : Kind::sub, lhs, rhs, op.begin);
    }
  }

  // term := unary (('*' | '/') unary)*
  std::uint32_t parse_term() {
    std::uint32_t lhs = parse_unary();
    for (;;) {
      const Token& t = peek();
      if (t.kind != Tok::op || (t.text[0] != '*' && t.text[0] != '/')) return lhs;
      const Token op = next();
      const std::uint32_t rhs = parse_unary();
      lhs = binary(op.text[0] == '*' ? Kind::mul : Kind::div, lhs, rhs, op.begin);
    }
  }

  // unary := ('-' | '+') unary | power. Every recursion passes here, so the
  // depth guard lives here.
  std::uint32_t parse_unary() {
    struct Guard {
      int& d;
      explicit Guard(int& depth) : d(depth) { ++d; }
      ~Guard() { --d; }
    } guard(parse_depth_);
    if (parse_depth_ > kMaxParseDepth)
      fail(peek().begin, "expression too deeply nested (more than " +
                             std::to_string(kMaxParseDepth) +
                             " levels of parentheses, signs or powers)");
    const Token& t = peek();
    if (t.kind == Tok::op && (t.text[0] == '-' || t.text[0] == '+')) {
      const Token op = next();
      const std::uint32_t operand = parse_unary();
      if (op.text[0] == '+') return operand;
      Node n;
      n.kind = Kind::neg;
      n.a = operand;
      n.column = op.begin + 1;
      return add_node(n);
    }
    return parse_power();
  }

  // power := primary ('^' unary)?  -- right-associative, binds tighter than
  // a leading unary minus (-x^2 = -(x^2)) but admits a signed exponent (x^-2).
  std::uint32_t parse_power() {
    const std::uint32_t base = parse_primary();
    const Token& t = peek();
    if (t.kind == Tok::op && t.text[0] == '^') {
      const Token op = next();
      const std::uint32_t exponent = parse_unary();
      return binary(Kind::pow, base, exponent, op.begin);
    }
    return base;
  }

  [[noreturn]] void fail_expected_operand(const Token& t) {
    const std::string what = "a number, a variable (x or y), pi, a function call or `(`";
    if (t.kind == Tok::end) {
      std::string reason = "unexpected end of expression: expected " + what;
      if (prev_.kind != Tok::end) reason += " after " + describe(prev_);
      fail(t.begin, reason);
    }
    std::string reason = "unexpected " + describe(t) + ": expected " + what;
    if (t.kind == Tok::op && t.text[0] == '*' && prev_.kind == Tok::op && prev_.text[0] == '*')
      reason += " (for powers write ^, e.g. x^2)";
    fail(t.begin, reason);
  }

  static std::string lowercase(std::string_view s) {
    std::string r(s);
    for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return r;
  }

  // " (names are case-sensitive: did you mean `sin`?)" when only case differs.
  static std::string case_hint(std::string_view name) {
    const std::string low = lowercase(name);
    if (low == name) return "";
    const char* known[] = {"x", "y", "pi", "sin", "cos", "tan", "exp", "log", "sqrt", "tanh",
                           "atan2", "pow"};
    for (const char* k : known)
      if (low == k) return std::string(" (names are case-sensitive: did you mean `") + k + "`?)";
    return "";
  }

  // primary := number | x | y | pi | function '(' args ')' | '(' expr ')'
  std::uint32_t parse_primary() {
    const Token& t = peek();
    if (t.kind == Tok::number) {
      const Token num = next();
      Node n;
      n.kind = Kind::konst;
      n.value = num.number;
      n.column = num.begin + 1;
      return add_node(n);
    }
    if (t.kind == Tok::lparen) {
      const Token open = next();
      const std::uint32_t inner = parse_expr();
      const Token& close = peek();
      if (close.kind == Tok::rparen) {
        next();
        return inner;
      }
      if (close.kind == Tok::end)
        fail(close.begin, "missing `)`: the `(` at column " + std::to_string(open.begin + 1) +
                              " is not closed");
      std::string reason = "expected an operator or `)` (to close the `(` at column " +
                           std::to_string(open.begin + 1) + "), found " + describe(close);
      if (close.kind == Tok::number || close.kind == Tok::name || close.kind == Tok::lparen)
        reason += " (implicit multiplication is not supported: write `*`)";
      fail(close.begin, reason);
    }
    if (t.kind != Tok::name) fail_expected_operand(t);

    const Token name = next();
    const std::string_view id = name.text;
    Node n;
    n.column = name.begin + 1;
    if (id == "x" || id == "y") {
      n.kind = id == "x" ? Kind::var_x : Kind::var_y;
      (id == "x" ? uses_x_ : uses_y_) = true;
      return add_node(n);
    }
    if (id == "pi") {
      n.kind = Kind::konst;
      n.value = std::numbers::pi;
      return add_node(n);
    }
    if (id == "z")
      fail(name.begin,
           "`z` is not allowed: alpha1 and phi are functions of x and y only (the paper's "
           "Sec. 2: alpha1 does not depend on z; alpha2 = sigma*z - phi)");
    const FnInfo* f = find_function(id);
    const bool called = peek().kind == Tok::lparen;
    if (!f) {
      std::string hint = case_hint(id);
      if (hint.empty() && id == "e")
        hint = " (there is no constant e: write exp(1), or exp(u) for e^u)";
      if (called)
        fail(name.begin, "unknown function `" + std::string(id) + "`: the functions are " +
                             kFunctionList + hint);
      fail(name.begin, "unknown name `" + std::string(id) +
                           "`: allowed are the variables x and y, the constant pi and the "
                           "functions " +
                           kFunctionList + hint);
    }
    if (!called)
      fail(peek().begin, "expected `(` after the function name `" + std::string(id) + "`, found " +
                             describe(peek()) + " (write " + std::string(id) +
                             (f->arity == 2 ? "(a, b))" : "(...))"));
    const Token open = next();
    std::uint32_t args[2] = {0, 0};
    int count = 0;
    if (peek().kind == Tok::rparen) {
      next();
    } else {
      for (;;) {
        const std::uint32_t arg = parse_expr();
        if (count < 2) args[count] = arg;
        ++count;
        const Token& sep = peek();
        if (sep.kind == Tok::comma) {
          next();
          continue;
        }
        if (sep.kind == Tok::rparen) {
          next();
          break;
        }
        if (sep.kind == Tok::end)
          fail(sep.begin, "missing `)`: the argument list of `" + std::string(id) +
                              "` opened at column " + std::to_string(open.begin + 1) +
                              " is not closed");
        std::string reason = "expected an operator, `,` or `)` in the arguments of `" +
                             std::string(id) + "`, found " + describe(sep);
        if (sep.kind == Tok::number || sep.kind == Tok::name || sep.kind == Tok::lparen)
          reason += " (implicit multiplication is not supported: write `*`)";
        fail(sep.begin, reason);
      }
    }
    if (count != f->arity)
      fail(name.begin, "wrong number of arguments for `" + std::string(id) + "`: expected " +
                           std::to_string(f->arity) + ", got " + std::to_string(count));
    if (f->fn == Fn::pow) return binary(Kind::pow, args[0], args[1], name.begin);
    n.kind = Kind::call;
    n.fn = f->fn;
    n.a = args[0];
    n.b = args[1];
    return add_node(n);
  }

  // -- constant folding --
  // Folds every constant subtree with the same double arithmetic as the tape.
  static std::optional<int> small_integer(double c) {
    if (c == std::trunc(c) && std::fabs(c) <= 64.0) return static_cast<int>(c);
    return std::nullopt;
  }

  static double apply(Kind k, Fn fn, double a, double b) {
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

  static bool binary_kind(const Node& n) {
    return n.kind == Kind::add || n.kind == Kind::sub || n.kind == Kind::mul ||
           n.kind == Kind::div || n.kind == Kind::pow ||
           (n.kind == Kind::call && (n.fn == Fn::atan2 || n.fn == Fn::pow));
  }

  bool is_const(std::uint32_t i) const { return nodes_[i].kind == Kind::konst; }

  void fold(std::uint32_t i) {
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

  // -- emission --
  // Operand of an instruction: a slot or a folded constant.
  struct Operand {
    bool is_const;
    double c;
    std::uint16_t slot;
  };

  Operand emit_instr(Op op, std::uint16_t a, std::uint16_t b, double c, int n = 0) {
    if (tape_.size() + 2 >= Expression::max_slots)
      fail(0, "expression too large: it needs more than " +
                  std::to_string(Expression::max_slots) +
                  " evaluation slots (the fixed scratch of the control loop)");
    Instr in;
    in.op = static_cast<std::uint8_t>(op);
    in.a = a;
    in.b = b;
    in.c = c;
    in.n = static_cast<std::int16_t>(n);
    tape_.push_back(in);
    return {false, 0.0, static_cast<std::uint16_t>(tape_.size() + 1)};
  }

  std::uint16_t slot_of(const Operand& o) {
    if (!o.is_const) return o.slot;
    return emit_instr(Op::konst, 0, 0, o.c).slot;
  }

  // The instruction that produced slot s if it is the last one emitted (in a
  // tree every slot has one consumer, so it may be rewritten in place).
  Instr* last_producer(std::uint16_t s) {
    if (s < 2 || tape_.empty() || s != tape_.size() + 1) return nullptr;
    return &tape_.back();
  }

  static bool has_op(const Instr* in, Op op) {
    return in != nullptr && in->op == static_cast<std::uint8_t>(op);
  }

  // c * a, absorbing the scale into the producer when exact (its scale is 1).
  Operand emit_scale(std::uint16_t a, double c) {
    Instr* p = last_producer(a);
    if ((has_op(p, Op::sq) || has_op(p, Op::powi)) && p->c == 1.0) {
      p->c = c;  // c * (1 * v) == c * v exactly
      return {false, 0.0, a};
    }
    return emit_instr(Op::mul_c, a, 0, c);
  }

  Operand emit(std::uint32_t i) {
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

  // -- polynomial fast path --
  static constexpr int kMaxPolyDegree = 16;
  static constexpr std::size_t kMaxPolyTerms = 32;

  struct Term {
    double c;
    int i, j;
  };
  using Poly = std::vector<Term>;

  static void add_term(Poly& p, const Term& t) {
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
  std::optional<Poly> to_poly(std::uint32_t i) const {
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

  static void set_poly(Expression& e, const Poly& p) {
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

  std::string_view src_;
  std::size_t pos_ = 0;
  Token tok_;
  Token prev_;
  bool have_tok_ = false;
  int parse_depth_ = 0;
  std::vector<Node> nodes_;
  std::vector<Instr> tape_;
  bool uses_x_ = false;
  bool uses_y_ = false;
};

Expression ExpressionCompiler::compile(std::string_view source) {
  ExpressionCompiler c(source);
  const std::uint32_t root = c.parse_all();
  c.fold(root);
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

// Polynomial fast path: powers of x and y once, then one pass over the terms.
template <int K>
inline Jet<K> ExpressionCompiler::run_poly(const Expression& e, double x, double y) noexcept {
  double xp[kMaxPolyDegree + 1];
  double yp[kMaxPolyDegree + 1];
  xp[0] = 1.0;
  yp[0] = 1.0;
  for (int k = 1; k <= e.poly_deg_x_; ++k) xp[k] = xp[k - 1] * x;
  for (int k = 1; k <= e.poly_deg_y_; ++k) yp[k] = yp[k - 1] * y;
  Jet<K> r = constant<K>(0.0);
  for (const Expression::PolyTerm& t : e.poly_) {
    const double xi = xp[t.i], yj = yp[t.j];
    r.v += t.c * xi * yj;
    if constexpr (K >= 1) {
      r.dx += t.ci * xp[t.i1] * yj;
      r.dy += t.cj * xi * yp[t.j1];
    }
    if constexpr (K == 2) {
      r.xx += t.cii * xp[t.i2] * yj;
      r.xy += t.cij * xp[t.i1] * yp[t.j1];
      r.yy += t.cjj * xi * yp[t.j2];
    }
  }
  return r;
}

// The interpreter: one pass over the tape, results in SSA slots on the stack.
template <int K>
Jet<K> ExpressionCompiler::run(const Expression& e, double x, double y) noexcept {
  Jet<K> s[Expression::max_slots];  // uninitialised on purpose: each slot is written before read
  s[0] = variable<K>(x, 0);
  s[1] = variable<K>(y, 1);
  const Instr* tape = e.tape_.data();
  const std::size_t size = e.tape_.size();
  for (std::size_t i = 0; i < size; ++i) {
    const Instr& in = tape[i];
    const Jet<K>& a = s[in.a];
    const double c = in.c;
    Jet<K>& r = s[i + 2];
    switch (static_cast<Op>(in.op)) {
      case Op::konst: r = constant<K>(c); break;
      case Op::add: r = map2(a, s[in.b], [](double p, double q) { return p + q; }); break;
      case Op::sub: r = map2(a, s[in.b], [](double p, double q) { return p - q; }); break;
      case Op::mul: r = mul(a, s[in.b]); break;
      case Op::div: r = div(a, s[in.b]); break;
      case Op::neg: r = map1(a, [](double p) { return -p; }); break;
      case Op::add_c: r = a; r.v = a.v + c; break;
      case Op::mul_c: r = map1(a, [c](double p) { return c * p; }); break;
      case Op::mul_add:
        r = map2(a, s[in.b], [c](double p, double q) { return p + c * q; });
        break;
      case Op::rsub_c: r = map1(a, [](double p) { return -p; }); r.v = c - a.v; break;
      case Op::div_c: r = map1(a, [c](double p) { return p / c; }); break;
      case Op::rdiv_c: {
        // f = c/a: f' = -f/a, f'' = 2f/a^2.
        const double f = c / a.v;
        const double f1 = K >= 1 ? -f / a.v : 0.0;
        r = chain1(a, f, f1, K == 2 ? -2.0 * f1 / a.v : 0.0);
        break;
      }
      case Op::sq: r = chain1(a, c * (a.v * a.v), K >= 1 ? 2.0 * c * a.v : 0.0, 2.0 * c); break;
      case Op::powi: {
        // f = c a^n: f' = c n a^(n-1), f'' = c n (n-1) a^(n-2); no log, so
        // negative bases are fine.
        const int n = in.n;
        const double f = c * ipow(a.v, n);
        const double f1 = K >= 1 ? c * n * ipow(a.v, n - 1) : 0.0;
        const double f2 = K == 2 ? c * (n * (n - 1)) * ipow(a.v, n - 2) : 0.0;
        r = chain1(a, f, f1, f2);
        break;
      }
      case Op::pow_c: {
        // Constant exponent: the b' log(a) term vanishes (no NaN for a < 0
        // from it).
        const double f = std::pow(a.v, c);
        const double f1 = K >= 1 ? c * std::pow(a.v, c - 1.0) : 0.0;
        const double f2 = K == 2 ? c * (c - 1.0) * std::pow(a.v, c - 2.0) : 0.0;
        r = chain1(a, f, f1, f2);
        break;
      }
      case Op::pow_base: {
        // f = c^a: f' = f log c, f'' = f log^2 c.
        const double f = std::pow(c, a.v);
        const double lc = K >= 1 ? std::log(c) : 0.0;
        r = chain1(a, f, f * lc, f * lc * lc);
        break;
      }
      case Op::pow: {
        const Jet<K>& b = s[in.b];
        Partials2 p{std::pow(a.v, b.v), 0, 0, 0, 0, 0};
        if constexpr (K >= 1) {
          // d/da = b a^(b-1), d/db = a^b log a.
          const double pb1 = std::pow(a.v, b.v - 1.0);
          const double la = std::log(a.v);
          p.fa = b.v * pb1;
          p.fb = p.f * la;
          if constexpr (K == 2) {
            p.faa = b.v * (b.v - 1.0) * std::pow(a.v, b.v - 2.0);
            p.fab = pb1 * (1.0 + b.v * la);
            p.fbb = p.fb * la;
          }
        }
        r = chain2(a, b, p);
        break;
      }
      case Op::sin: {
        const double sn = std::sin(a.v);
        if constexpr (K == 0) {
          r = {sn};
        } else {
          r = chain1(a, sn, std::cos(a.v), -sn);
        }
        break;
      }
      case Op::cos: {
        const double cs = std::cos(a.v);
        if constexpr (K == 0) {
          r = {cs};
        } else {
          r = chain1(a, cs, -std::sin(a.v), -cs);
        }
        break;
      }
      case Op::tan: {
        // tan' = 1 + tan^2, tan'' = 2 tan (1 + tan^2).
        const double t = std::tan(a.v);
        const double f1 = 1.0 + t * t;
        r = chain1(a, t, f1, 2.0 * t * f1);
        break;
      }
      case Op::exp: {
        const double ex = std::exp(a.v);
        r = chain1(a, ex, ex, ex);
        break;
      }
      case Op::log: {
        // log' = 1/a, log'' = -1/a^2.
        const double inv = K >= 1 ? 1.0 / a.v : 0.0;
        r = chain1(a, std::log(a.v), inv, -inv * inv);
        break;
      }
      case Op::sqrt: {
        // sqrt' = 1/(2 sqrt a), sqrt'' = -1/(4 a sqrt a).
        const double sq = std::sqrt(a.v);
        r = chain1(a, sq, K >= 1 ? 0.5 / sq : 0.0, K == 2 ? -0.25 / (sq * a.v) : 0.0);
        break;
      }
      case Op::tanh: {
        // tanh' = 1 - tanh^2, tanh'' = -2 tanh (1 - tanh^2).
        const double t = std::tanh(a.v);
        const double f1 = 1.0 - t * t;
        r = chain1(a, t, f1, -2.0 * t * f1);
        break;
      }
      case Op::atan2: {
        // f = atan2(u, v), q = u^2 + v^2: f_u = v/q, f_v = -u/q,
        // f_uu = -2uv/q^2, f_uv = (u^2 - v^2)/q^2, f_vv = 2uv/q^2.
        const Jet<K>& b = s[in.b];
        Partials2 p{std::atan2(a.v, b.v), 0, 0, 0, 0, 0};
        if constexpr (K >= 1) {
          const double u = a.v, v = b.v;
          const double q = u * u + v * v;
          p.fa = v / q;
          p.fb = -u / q;
          if constexpr (K == 2) {
            const double q2 = q * q;
            p.faa = -2.0 * u * v / q2;
            p.fab = (u * u - v * v) / q2;
            p.fbb = 2.0 * u * v / q2;
          }
        }
        r = chain2(a, b, p);
        break;
      }
    }
  }
  return s[e.result_];
}

Expression Expression::compile(std::string_view source) { return ExpressionCompiler::compile(source); }

double Expression::value(double x, double y) const noexcept {
  return ExpressionCompiler::eval<0>(*this, x, y).v;
}

PlanarGrad Expression::eval_grad(double x, double y) const noexcept {
  const Jet<1> j = ExpressionCompiler::eval<1>(*this, x, y);
  return {j.v, j.dx, j.dy};
}

PlanarHessian Expression::eval_hessian(double x, double y) const noexcept {
  const Jet<2> j = ExpressionCompiler::eval<2>(*this, x, y);
  return {j.v, j.dx, j.dy, j.xx, j.xy, j.yy};
}

bool Expression::uses_variable(char v) const noexcept {
  return v == 'x' ? uses_x_ : v == 'y' ? uses_y_ : false;
}

}  // namespace perimeter::curve
