// SPDX-License-Identifier: MIT
// The expression lexer: the source string cut into tokens (numbers, names,
// operators, parentheses, commas), with the messages for malformed input.
#include "perimeter/curve/expression_internal.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <string>
#include <system_error>

namespace perimeter::curve {

using namespace detail;

ExpressionCompiler::Token ExpressionCompiler::lex() {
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

ExpressionCompiler::Token ExpressionCompiler::lex_number(std::size_t i) {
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

std::string ExpressionCompiler::describe(const Token& t) {
  if (t.kind == Tok::end) return "the end of the expression";
  // Appended piecewise: g++ 12 warns falsely (-Wrestrict) on "`" + string.
  std::string r;
  r += '`';
  r.append(t.text);
  r += '`';
  return r;
}

}  // namespace perimeter::curve
