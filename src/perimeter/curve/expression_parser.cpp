// SPDX-License-Identifier: MIT
// The expression parser: recursive descent from tokens to the AST (the
// grammar of DESIGN.md, "Expressions"), with the built-in functions and the
// error messages that name the column and suggest the fix.
#include "perimeter/curve/expression_internal.hpp"

#include <algorithm>
#include <cctype>
#include <numbers>
#include <string>

namespace perimeter::curve {

using namespace detail;

namespace {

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

std::uint32_t ExpressionCompiler::add_node(Node n) {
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

std::uint32_t ExpressionCompiler::binary(Kind k, std::uint32_t a, std::uint32_t b, std::size_t offset) {
  Node n;
  n.kind = k;
  n.a = a;
  n.b = b;
  n.column = offset + 1;
  return add_node(n);
}

std::uint32_t ExpressionCompiler::parse_all() {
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
std::uint32_t ExpressionCompiler::parse_expr() {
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
std::uint32_t ExpressionCompiler::parse_term() {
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
std::uint32_t ExpressionCompiler::parse_unary() {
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
std::uint32_t ExpressionCompiler::parse_power() {
  const std::uint32_t base = parse_primary();
  const Token& t = peek();
  if (t.kind == Tok::op && t.text[0] == '^') {
    const Token op = next();
    const std::uint32_t exponent = parse_unary();
    return binary(Kind::pow, base, exponent, op.begin);
  }
  return base;
}

void ExpressionCompiler::fail_expected_operand(const Token& t) {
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

std::string ExpressionCompiler::lowercase(std::string_view s) {
  std::string r(s);
  for (char& c : r) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return r;
}

// " (names are case-sensitive: did you mean `sin`?)" when only case differs.
std::string ExpressionCompiler::case_hint(std::string_view name) {
  const std::string low = lowercase(name);
  if (low == name) return "";
  const char* known[] = {"x", "y", "pi", "sin", "cos", "tan", "exp", "log", "sqrt", "tanh",
                         "atan2", "pow"};
  for (const char* k : known)
    if (low == k) return std::string(" (names are case-sensitive: did you mean `") + k + "`?)";
  return "";
}

// primary := number | x | y | pi | function '(' args ')' | '(' expr ')'
std::uint32_t ExpressionCompiler::parse_primary() {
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

}  // namespace perimeter::curve
