// SPDX-License-Identifier: MIT
#pragma once
// The one number formatter (issue 15 item 6): every file, message and
// report that writes a double as text goes through these, so that the
// forms cannot drift apart. Two forms exist:
//
// - shortest(v): the shortest text that reads back to the same double
//   (std::to_chars), 0.2 not 0.20000000000000001, "-0" keeps its sign. The
//   run folder's CSV files, campaign outputs, fitted values written back.
// - general(v, p): printf's "%.*g" with p significant digits (what
//   std::ostream writes with precision(p), and std::to_chars with
//   chars_format::general and precision p: the three are specified alike).
//   p = 17 reads back exactly too, in a fixed-width form (%.17g: scenario.yaml,
//   `perimeter control`); smaller p for messages and reports.
//
// Non-finite values print as to_chars / printf do ("inf", "-inf", "nan");
// callers that must never print them (DESIGN.md: never a NaN in the output)
// check first, e.g. general_or_named().

#include <charconv>
#include <cmath>
#include <string>
#include <string_view>

namespace perimeter::format {

/// Appends shortest(v) to out (no allocation beyond out's growth).
inline void append_shortest(std::string& out, double v) {
  char b[32];
  const auto r = std::to_chars(b, b + sizeof b, v);
  out.append(b, r.ptr);
}

/// The shortest text that reads back to v.
inline std::string shortest(double v) {
  std::string s;
  append_shortest(s, v);
  return s;
}

/// Appends general(v, significant) to out.
inline void append_general(std::string& out, double v, int significant) {
  char b[64];
  const auto r = std::to_chars(b, b + sizeof b, v, std::chars_format::general, significant);
  out.append(b, r.ptr);
}

/// printf's "%.*g": `significant` significant digits, trailing zeros dropped.
inline std::string general(double v, int significant) {
  std::string s;
  append_general(s, v, significant);
  return s;
}

/// general(v, significant), but a non-finite value is named in words
/// ("(not a number)", "(+infinite)", "(-infinite)"): for reports that must
/// not print nan or inf as a figure.
inline std::string general_or_named(double v, int significant) {
  if (std::isnan(v)) return "(not a number)";
  if (std::isinf(v)) return v > 0 ? "(+infinite)" : "(-infinite)";
  return general(v, significant);
}

/// The offset of the first byte that is not part of a well-formed UTF-8
/// sequence (RFC 3629: no overlong forms, no surrogates, nothing above
/// U+10FFFF), or std::string_view::npos when `text` is valid UTF-8. Text
/// that ends up in JSON (summary.json, `check --json`) or a folder name must
/// be valid UTF-8.
inline std::size_t first_invalid_utf8(std::string_view text) noexcept {
  const auto* b = reinterpret_cast<const unsigned char*>(text.data());
  const std::size_t n = text.size();
  std::size_t i = 0;
  auto cont = [&](std::size_t k, unsigned char lo = 0x80, unsigned char hi = 0xBF) {
    return i + k < n && b[i + k] >= lo && b[i + k] <= hi;
  };
  while (i < n) {
    const unsigned char c = b[i];
    std::size_t len = 0;
    if (c < 0x80) {
      len = 1;
    } else if (c >= 0xC2 && c <= 0xDF) {
      len = cont(1) ? 2 : 0;
    } else if (c == 0xE0) {
      len = cont(1, 0xA0) && cont(2) ? 3 : 0;
    } else if ((c >= 0xE1 && c <= 0xEC) || c == 0xEE || c == 0xEF) {
      len = cont(1) && cont(2) ? 3 : 0;
    } else if (c == 0xED) {
      len = cont(1, 0x80, 0x9F) && cont(2) ? 3 : 0;  // no surrogates
    } else if (c == 0xF0) {
      len = cont(1, 0x90) && cont(2) && cont(3) ? 4 : 0;
    } else if (c >= 0xF1 && c <= 0xF3) {
      len = cont(1) && cont(2) && cont(3) ? 4 : 0;
    } else if (c == 0xF4) {
      len = cont(1, 0x80, 0x8F) && cont(2) && cont(3) ? 4 : 0;  // up to U+10FFFF
    }
    if (len == 0) return i;
    i += len;
  }
  return std::string_view::npos;
}

}  // namespace perimeter::format
