// SPDX-License-Identifier: MIT
#pragma once
// The few CSV rules of the files users hand us (positions, survey points):
// comma-separated fields, no quoting, blanks and a trailing CR around a
// field ignored.

#include <string>
#include <string_view>
#include <vector>

namespace perimeter::io {

/// s without leading and trailing spaces, tabs and CRs.
inline std::string trim_field(std::string_view s) {
  std::size_t a = 0, b = s.size();
  while (a < b && (s[a] == ' ' || s[a] == '\t' || s[a] == '\r')) ++a;
  while (b > a && (s[b - 1] == ' ' || s[b - 1] == '\t' || s[b - 1] == '\r')) --b;
  return std::string(s.substr(a, b - a));
}

/// The comma-separated fields of one line, each trimmed.
inline std::vector<std::string> split_fields(std::string_view line) {
  std::vector<std::string> out;
  std::size_t start = 0;
  for (;;) {
    const std::size_t comma = line.find(',', start);
    out.push_back(trim_field(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return out;
}

}  // namespace perimeter::io
