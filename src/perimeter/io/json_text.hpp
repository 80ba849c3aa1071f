// SPDX-License-Identifier: MIT
#pragma once

#include <string>

namespace perimeter::io {

/// The text of every JSON file and report the project writes: `indent`
/// spaces per level and a final newline (indent < 0: one line, no newline).
/// A string that is not valid UTF-8 (a file name, a scenario name from an
/// older folder) is written with U+FFFD in place of the bad bytes instead
/// of throwing half-way through an output (nlohmann's default).
template <class Json>
std::string json_text(const Json& j, int indent = 2) {
  std::string s = j.dump(indent, ' ', false, Json::error_handler_t::replace);
  if (indent >= 0) s += '\n';
  return s;
}

}  // namespace perimeter::io
